//! Where things are in a generated street scene, in ground coordinates (metres; X forward,
//! Y left; the camera stands on the sidewalk looking along the street).
//!
//! From the right: a far sidewalk, the road (with a dashed centre line and parking bays
//! along our curb), a speedway (bike lane), our sidewalk crossed by a band of bricks, grass
//! with trees and bushes, a tiled plaza before a building whose facade (wall) has an
//! entrance with a staircase.

use super::rng::SplitMix64;

/// Terrain ids, in the order of the paper's data (0 sidewalk … 5 road).
pub mod terrain {
    pub const SIDEWALK: u8 = 0;
    pub const GRASS: u8 = 1;
    pub const SPEEDWAY: u8 = 2;
    pub const TILES: u8 = 3;
    pub const BRICKS: u8 = 4;
    pub const ROAD: u8 = 5;
    pub const UNKNOWN: u8 = 255;
    pub const NAMES: [(u8, &str); 6] = [
        (SIDEWALK, "sidewalk"),
        (GRASS, "grass"),
        (SPEEDWAY, "speedway"),
        (TILES, "tiles"),
        (BRICKS, "bricks"),
        (ROAD, "road"),
    ];
}

/// Terrain-mark ids of the PARKING features.
pub mod mark {
    pub const NONE: u8 = 0;
    pub const LANE_LINE: u8 = 1;
    pub const PARKING_LINE: u8 = 2;
}

/// The ten object classes of the CONTINGENCY domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Class {
    Barricade,
    Board,
    Bush,
    Car,
    Entrance,
    Person,
    Pole,
    Staircase,
    Tree,
    Wall,
}

impl Class {
    pub const ALL: [Class; 10] = [
        Class::Barricade,
        Class::Board,
        Class::Bush,
        Class::Car,
        Class::Entrance,
        Class::Person,
        Class::Pole,
        Class::Staircase,
        Class::Tree,
        Class::Wall,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Class::Barricade => "barricade",
            Class::Board => "board",
            Class::Bush => "bush",
            Class::Car => "car",
            Class::Entrance => "entrance",
            Class::Person => "person",
            Class::Pole => "pole",
            Class::Staircase => "staircase",
            Class::Tree => "tree",
            Class::Wall => "wall",
        }
    }
}

/// An upright planar object: a rectangle `width × height` standing on the ground at
/// `base`, whose plane has the horizontal normal `normal`; `shape` cuts it out.
#[derive(Debug, Clone, Copy)]
pub struct Object {
    pub class: Class,
    pub base: [f32; 2],
    pub normal: [f32; 2],
    pub width: f32,
    pub height: f32,
    /// Per-object variation (clothes colour, car paint…).
    pub tint: f32,
}

/// Band boundaries across the street (Y, metres) and the features along it.
#[derive(Debug, Clone)]
pub struct Layout {
    pub far_curb: f32,
    pub curb: f32,
    pub speedway_edge: f32,
    pub grass_edge: f32,
    pub bricks: (f32, f32),
    pub plaza: (f32, f32, f32),
    pub facade: f32,
    pub entrance: (f32, f32),
    pub parking: (f32, f32),
    pub objects: Vec<Object>,
}

const BAY_WIDTH: f32 = 2.6;
const BAY_DEPTH: f32 = 2.2;
const LINE_WIDTH: f32 = 0.15;

impl Layout {
    pub fn random(rng: &mut SplitMix64) -> Layout {
        let curb = rng.range(-3.2, -2.6);
        let speedway_edge = curb + rng.range(0.9, 1.2);
        let grass_edge = speedway_edge + rng.range(2.8, 3.6);
        let bricks_start = rng.range(14.0, 22.0);
        let plaza_y = grass_edge + rng.range(3.0, 4.5);
        let facade = plaza_y + rng.range(6.0, 8.0);
        let entrance_x = rng.range(14.0, 20.0);
        let plaza = (
            entrance_x - rng.range(5.0, 8.0),
            entrance_x + rng.range(7.0, 10.0),
            plaza_y,
        );
        let parking_start = rng.range(9.0, 14.0);
        let mut layout = Layout {
            far_curb: curb - rng.range(7.0, 8.0),
            curb,
            speedway_edge,
            grass_edge,
            bricks: (bricks_start, bricks_start + rng.range(2.5, 4.0)),
            plaza,
            facade,
            entrance: (entrance_x, entrance_x + 2.8),
            parking: (parking_start, parking_start + 5.0 * BAY_WIDTH),
            objects: Vec::new(),
        };
        layout.place_objects(rng);
        layout
    }

    /// Terrain id and terrain-mark id at a ground point.
    pub fn terrain_at(&self, x: f32, y: f32) -> (u8, u8) {
        use terrain::*;
        if y < self.far_curb - 4.0 {
            return (GRASS, mark::NONE);
        }
        if y < self.far_curb {
            return (SIDEWALK, mark::NONE);
        }
        if y < self.curb {
            return (ROAD, self.road_mark(x, y));
        }
        if y < self.speedway_edge {
            return (SPEEDWAY, mark::NONE);
        }
        if y < self.grass_edge {
            let t = if x >= self.bricks.0 && x < self.bricks.1 {
                BRICKS
            } else {
                SIDEWALK
            };
            return (t, mark::NONE);
        }
        let (px0, px1, py) = self.plaza;
        if y >= py && y < self.facade && x >= px0 && x < px1 {
            return (TILES, mark::NONE);
        }
        // A tiled path from the sidewalk to the plaza.
        if y >= self.grass_edge && y < py && x >= self.entrance.0 - 0.5 && x < self.entrance.1 + 0.5
        {
            return (TILES, mark::NONE);
        }
        (GRASS, mark::NONE)
    }

    fn road_mark(&self, x: f32, y: f32) -> u8 {
        let centre = (self.far_curb + self.curb) / 2.0;
        if (y - centre).abs() < LINE_WIDTH / 2.0 && x.rem_euclid(6.0) < 3.0 {
            return mark::LANE_LINE;
        }
        let (p0, p1) = self.parking;
        if y > self.curb - BAY_DEPTH && x >= p0 - LINE_WIDTH / 2.0 && x <= p1 + LINE_WIDTH / 2.0 {
            let along = (x - p0).rem_euclid(BAY_WIDTH);
            let across_line = (y - (self.curb - BAY_DEPTH)).abs() < LINE_WIDTH / 2.0;
            if !(LINE_WIDTH..=BAY_WIDTH - LINE_WIDTH / 2.0).contains(&along) || across_line {
                return mark::PARKING_LINE;
            }
        }
        mark::NONE
    }

    fn place_objects(&mut self, rng: &mut SplitMix64) {
        let mut put =
            |class: Class, x: f32, y: f32, width: f32, height: f32, rng: &mut SplitMix64| {
                // Upright objects face the camera; building parts lie in the facade's plane.
                let normal = match class {
                    Class::Wall | Class::Entrance | Class::Staircase => [0.0, -1.0],
                    _ => {
                        let r = (x * x + y * y).sqrt().max(1e-3);
                        [-x / r, -y / r]
                    }
                };
                self.objects.push(Object {
                    class,
                    base: [x, y],
                    normal,
                    width,
                    height,
                    tint: rng.unit(),
                });
            };
        let (side0, side1) = (self.speedway_edge + 0.4, self.grass_edge - 0.4);
        let facade = self.facade;
        let (e0, e1) = self.entrance;
        put(Class::Wall, 60.0, facade, 160.0, rng.range(8.0, 12.0), rng);
        put(
            Class::Entrance,
            (e0 + e1) / 2.0,
            facade - 0.02,
            e1 - e0,
            2.7,
            rng,
        );
        put(
            Class::Staircase,
            (e0 + e1) / 2.0,
            facade - 1.2,
            e1 - e0 + 1.6,
            0.6,
            rng,
        );
        for _ in 0..rng.int(3, 5) {
            let (x, y) = (rng.range(5.0, 35.0), rng.range(side0, side1));
            put(Class::Person, x, y, 0.55, rng.range(1.6, 1.9), rng);
        }
        let (px0, px1, py) = self.plaza;
        put(
            Class::Person,
            rng.range(px0, px1),
            rng.range(py + 1.0, facade - 2.0),
            0.55,
            1.75,
            rng,
        );
        let mut x = rng.range(6.0, 10.0);
        while x < 55.0 {
            put(Class::Pole, x, self.speedway_edge + 0.25, 0.16, 4.5, rng);
            x += rng.range(12.0, 20.0);
        }
        for _ in 0..rng.int(2, 4) {
            let y = rng.range(self.grass_edge + 1.5, self.plaza.2 - 1.0);
            put(
                Class::Tree,
                rng.range(8.0, 50.0),
                y,
                rng.range(2.5, 3.5),
                rng.range(4.5, 7.0),
                rng,
            );
        }
        for _ in 0..rng.int(2, 4) {
            let y = rng.range(self.grass_edge + 0.6, self.plaza.2 - 0.5);
            put(
                Class::Bush,
                rng.range(6.0, 40.0),
                y,
                rng.range(1.0, 1.8),
                rng.range(0.6, 1.0),
                rng,
            );
        }
        let (p0, p1) = self.parking;
        let bays = ((p1 - p0) / BAY_WIDTH) as u32;
        for bay in 0..bays {
            // Leave some bays free so that PARKING has somewhere to park.
            if rng.unit() < 0.5 {
                let x = p0 + (bay as f32 + 0.5) * BAY_WIDTH;
                put(Class::Car, x, self.curb - BAY_DEPTH / 2.0, 1.9, 1.5, rng);
            }
        }
        for _ in 0..rng.int(1, 2) {
            let y = rng.range(self.far_curb + 1.5, self.curb - BAY_DEPTH - 1.0);
            put(Class::Car, rng.range(12.0, 50.0), y, 1.9, 1.5, rng);
        }
        put(
            Class::Barricade,
            rng.range(10.0, 25.0),
            self.curb + 0.4,
            1.6,
            1.0,
            rng,
        );
        put(
            Class::Board,
            rng.range(8.0, 30.0),
            side1 - 0.2,
            0.8,
            1.7,
            rng,
        );
    }
}
