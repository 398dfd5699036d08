//! A scene large enough that loading it takes seconds (included with `#[path]`): for
//! tests of what a long command does when it is interrupted.

use std::path::Path;

use image::{GrayImage, ImageFormat, RgbImage};

/// Object classes of the DROPOFF domain that get a mask, in this order.
const CLASSES: [&str; 10] = [
    "person",
    "car",
    "pole",
    "bush",
    "tree",
    "wall",
    "board",
    "barricade",
    "entrance",
    "staircase",
];

/// Writes a `width × height` scene in the DROPOFF domain to `dir`: an image, a terrain map
/// of sidewalk and road below the horizon, and `masks` object masks (at most 10), each a
/// band of its own. Rows repeat, so the files are written (and compressed) quickly; what
/// loading costs is the pixels, not their variety.
pub fn write_big_scene(dir: &Path, width: u32, height: u32, masks: usize) {
    std::fs::create_dir_all(dir.join("masks")).unwrap();
    let (w, h) = (width as usize, height as usize);
    let horizon = h / 2;
    let rows = |row: &dyn Fn(usize) -> Vec<u8>, channels: usize| {
        let mut data = vec![0u8; w * h * channels];
        for (y, line) in data.chunks_mut(w * channels).enumerate() {
            line.copy_from_slice(&row(y));
        }
        data
    };
    let sky = (0..w * 3).map(|i| (i % 251) as u8).collect::<Vec<u8>>();
    let ground = (0..w * 3).map(|i| (i % 13) as u8 * 9).collect::<Vec<u8>>();
    let image = RgbImage::from_raw(
        width,
        height,
        rows(
            &|y| {
                if y < horizon {
                    sky.clone()
                } else {
                    ground.clone()
                }
            },
            3,
        ),
    )
    .unwrap();
    image
        .save_with_format(dir.join("image.png"), ImageFormat::Png)
        .unwrap();
    let terrain_row = (0..w)
        .map(|x| if x < w / 2 { 0 } else { 5 })
        .collect::<Vec<u8>>();
    let terrain = rows(
        &|y| {
            if y < horizon {
                vec![255; w]
            } else {
                terrain_row.clone()
            }
        },
        1,
    );
    GrayImage::from_raw(width, height, terrain)
        .unwrap()
        .save_with_format(dir.join("terrain.png"), ImageFormat::Png)
        .unwrap();
    let mut mask_lines = String::new();
    for (k, class) in CLASSES.iter().take(masks).enumerate() {
        let band = (0..w)
            .map(|x| if x * CLASSES.len() / w == k { 255 } else { 0 })
            .collect::<Vec<u8>>();
        let mask = rows(
            &|y| {
                if y > horizon && y < horizon + h / 8 {
                    band.clone()
                } else {
                    vec![0; w]
                }
            },
            1,
        );
        GrayImage::from_raw(width, height, mask)
            .unwrap()
            .save_with_format(dir.join(format!("masks/{class}.png")), ImageFormat::Png)
            .unwrap();
        mask_lines.push_str(&format!("{class} = \"masks/{class}.png\"\n"));
    }
    let f = width as f32 * 0.6;
    let manifest = format!(
        r#"version = 1
image = "image.png"

[camera]
fx = {f}
fy = {f}
cx = {cx}
cy = {cy}
height = 1.4
pitch = 6.0
roll = 0.0

[terrain]
map = "terrain.png"
unknown = [255]

[terrain.classes]
0 = "sidewalk"
5 = "road"

[objects.masks]
{mask_lines}"#,
        cx = width as f32 / 2.0 - 0.5,
        cy = height as f32 / 2.0 - 0.5,
    );
    std::fs::write(dir.join("scene.toml"), manifest).unwrap();
}
