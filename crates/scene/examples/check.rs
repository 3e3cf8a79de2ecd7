//! Loads a scene file (or the default scene) and prints its summary, or the error.
//! `cargo run -p scene --example check -- scenes/mirror.toml`
fn main() {
    let result = match std::env::args().nth(1) {
        Some(path) => scene::load(path),
        None => Ok(scene::default_scene()),
    };
    match result {
        Ok(s) => print!("{}", s.summary()),
        Err(e) => {
            eprintln!("error: {e}");
            if let Some(x) = e.excerpt() {
                eprintln!("{x}");
            }
            std::process::exit(1);
        }
    }
}
