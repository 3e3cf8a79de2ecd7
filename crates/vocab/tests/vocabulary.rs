//! The trait's parsing, listing and cycling on a small vocabulary of its own.

use vocab::{Vocabulary, describe, names};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shape {
    Cube,
    Sphere,
    Dual,
}

impl Vocabulary for Shape {
    const CONCEPT: &'static str = "shape";
    const ALL: &'static [Self] = &[Shape::Cube, Shape::Sphere, Shape::Dual];
    fn name(self) -> &'static str {
        match self {
            Shape::Cube => "cube",
            Shape::Sphere => "sphere",
            Shape::Dual => "dual-paraboloid",
        }
    }
    fn aliases(self) -> &'static [&'static str] {
        match self {
            Shape::Sphere => &["sphere-map", "mirrorball"],
            _ => &[],
        }
    }
    fn description(self) -> &'static str {
        match self {
            Shape::Cube => "six faces",
            Shape::Sphere => "a mirror ball",
            Shape::Dual => "two paraboloids",
        }
    }
}
vocab::display_and_from_str!(Shape);

#[test]
fn names_and_aliases_parse_to_their_value() {
    for &s in Shape::ALL {
        assert_eq!(Shape::from_name(s.name()), Ok(s));
        assert_eq!(s.to_string().parse::<Shape>(), Ok(s));
        for a in s.aliases() {
            assert_eq!(a.parse::<Shape>(), Ok(s), "alias {a}");
        }
    }
    assert_eq!(" Sphere-Map ".parse::<Shape>(), Ok(Shape::Sphere));
    assert_eq!("dual_paraboloid".parse::<Shape>(), Ok(Shape::Dual));
}

#[test]
fn an_unknown_name_lists_every_name_but_no_alias() {
    let e = "torus".parse::<Shape>().unwrap_err();
    assert_eq!(e.known, "cube, sphere, dual-paraboloid");
    assert_eq!(
        e.to_string(),
        "unknown shape \"torus\": use one of cube, sphere, dual-paraboloid"
    );
    assert_eq!(names::<Shape>(), e.known);
}

#[test]
fn describe_has_a_line_per_value_and_next_wraps() {
    assert_eq!(
        describe::<Shape>(),
        "cube: six faces\nsphere: a mirror ball\ndual-paraboloid: two paraboloids"
    );
    assert_eq!(Shape::Cube.next(), Shape::Sphere);
    assert_eq!(Shape::Dual.next(), Shape::Cube);
}
