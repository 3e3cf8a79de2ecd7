//! Writes tiny OpenEXR seeds for the image fuzz targets into the folder named by the first
//! argument: an 8x4 half-float RGB panorama in every compression the `exr` crate writes,
//! one tiled, one luminance-only and one with a non-RGB layer first — the variants
//! `speculum convert` (ZIP, f32, scan lines) never writes. Run by `fuzz/make-corpus.sh`.

use exr::prelude::*;

fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).expect("an output folder"));
    let rgb = |p: Vec2<usize>| {
        (
            f16::from_f32(p.x() as f32 / 8.0),
            f16::from_f32(p.y() as f32 / 4.0),
            f16::from_f32(0.25),
        )
    };
    let write = |name: &str, image: &dyn Fn(&std::path::Path)| {
        image(&dir.join(name));
    };
    // The RGB panorama with this compression and block layout.
    let rgb_file = |name: String, compression: Compression, blocks: Blocks| {
        let encoding = Encoding {
            compression,
            blocks,
            line_order: LineOrder::Increasing,
        };
        let layer = Layer::new(
            (8, 4),
            LayerAttributes::default(),
            encoding,
            SpecificChannels::rgb(rgb),
        );
        Image::from_layer(layer)
            .write()
            .to_file(dir.join(name))
            .expect("written");
    };
    for (name, compression) in [
        ("none", Compression::Uncompressed),
        ("rle", Compression::RLE),
        ("zips", Compression::ZIP1),
        ("zip", Compression::ZIP16),
        ("piz", Compression::PIZ),
        ("pxr24", Compression::PXR24),
        ("b44", Compression::B44),
        ("b44a", Compression::B44A),
    ] {
        rgb_file(format!("exr-{name}.exr"), compression, Blocks::ScanLines);
    }
    rgb_file(
        "exr-tiled.exr".into(),
        Compression::ZIP16,
        Blocks::Tiles(Vec2(4, 4)),
    );
    write("exr-luminance.exr", &|path| {
        let y = SpecificChannels::build()
            .with_channel("Y")
            .with_pixel_fn(|p: Vec2<usize>| (f16::from_f32(p.x() as f32 / 8.0),));
        let layer = Layer::new(
            (8, 4),
            LayerAttributes::default(),
            Encoding::FAST_LOSSLESS,
            y,
        );
        Image::from_layer(layer)
            .write()
            .to_file(path)
            .expect("written");
    });
    write("exr-two-layers.exr", &|path| {
        let depth = SpecificChannels::build()
            .with_channel("Z")
            .with_pixel_fn(|_: Vec2<usize>| (1.0f32,));
        let first = Layer::new(
            (8, 4),
            LayerAttributes::named("depth"),
            Encoding::FAST_LOSSLESS,
            depth,
        );
        let second = Layer::new(
            (8, 4),
            LayerAttributes::named("colour"),
            Encoding::FAST_LOSSLESS,
            SpecificChannels::rgb(rgb),
        );
        let attributes = ImageAttributes::new(IntegerBounds::from_dimensions((8, 4)));
        Image::empty(attributes)
            .with_layer(first)
            .with_layer(second)
            .write()
            .to_file(path)
            .expect("written");
    });
}
