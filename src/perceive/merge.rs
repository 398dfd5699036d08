//! Combining the results of several models into one scene's maps.
//!
//! Takes class maps, object masks and depth maps one model at a time, in file order;
//! produces the terrain map, object masks and depth of the scene. Rules: a pixel's terrain
//! is the first segmentation model's that maps its class to a terrain (later models fill
//! only pixels still unknown); an object's mask is the union over every model reporting
//! it; there is at most one depth map (the config allows one depth model).

use std::collections::BTreeMap;

use super::config::{DepthValues, SegmentationConfig};
use super::segmentation::ClassMap;
use super::UNKNOWN_TERRAIN;
use crate::scene::Camera;

/// The scene's maps so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    pub terrain: Vec<u8>,
    pub objects: BTreeMap<String, Vec<bool>>,
    pub depth: Option<Vec<f32>>,
    /// A depth model's output waiting to be fitted to the ground once every model has run
    /// (the fit uses the terrain, which a later model may give).
    pub pending_fit: Option<PendingFit>,
}

/// Raw depth output (model units, per image pixel) to fit with [`super::depth::fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct PendingFit {
    pub model: String,
    pub values: DepthValues,
    pub raw: Vec<f32>,
}

impl Merged {
    /// No terrain, no objects, no depth, for `n` pixels.
    pub fn new(n: usize) -> Merged {
        Merged {
            terrain: vec![UNKNOWN_TERRAIN; n],
            objects: BTreeMap::new(),
            depth: None,
            pending_fit: None,
        }
    }

    /// Adds a segmentation model's classes; `terrain_ids` gives each terrain name its id.
    pub fn add_segmentation(
        &mut self,
        cfg: &SegmentationConfig,
        map: &ClassMap,
        terrain_ids: &BTreeMap<String, u8>,
    ) {
        // Keys were checked to be class indices when the config was parsed.
        let index = |k: &String| k.parse::<u32>().unwrap_or(u32::MAX);
        let largest = cfg.terrains.keys().map(index).max().unwrap_or(0) as usize;
        let mut lut = vec![UNKNOWN_TERRAIN; largest + 1];
        for (k, name) in &cfg.terrains {
            if let (Some(slot), Some(id)) = (lut.get_mut(index(k) as usize), terrain_ids.get(name))
            {
                *slot = *id;
            }
        }
        for (px, &c) in self.terrain.iter_mut().zip(&map.classes) {
            if *px == UNKNOWN_TERRAIN {
                *px = lut.get(c as usize).copied().unwrap_or(UNKNOWN_TERRAIN);
            }
        }
        for (k, object) in &cfg.objects {
            let k = index(k);
            let mask: Vec<bool> = map.classes.iter().map(|&c| c == k).collect();
            self.add_object(object, mask);
        }
    }

    /// Usable ground per pixel for a depth fit: the flat-ground optical depth where the
    /// pixel has a known terrain and no object (every non-object pixel when no model
    /// gives terrain), within `max_range`.
    pub fn ground_depths(&self, camera: &Camera, width: u32, max_range: f32) -> Vec<Option<f32>> {
        let any_terrain = self.terrain.iter().any(|&t| t != UNKNOWN_TERRAIN);
        (0..self.terrain.len())
            .map(|i| {
                if any_terrain && self.terrain[i] == UNKNOWN_TERRAIN {
                    return None;
                }
                if self.objects.values().any(|m| m[i]) {
                    return None;
                }
                let (u, v) = ((i as u32 % width) as f32, (i as u32 / width) as f32);
                let [x, y, depth] = camera.ground_hit(u, v)?;
                (x.hypot(y) <= max_range).then_some(depth)
            })
            .collect()
    }

    /// Joins `mask` into the object's mask (declaring the object if it is new).
    pub fn add_object(&mut self, object: &str, mask: Vec<bool>) {
        match self.objects.get_mut(object) {
            Some(old) => old.iter_mut().zip(mask).for_each(|(a, b)| *a |= b),
            None => {
                self.objects.insert(object.to_string(), mask);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(terrains: &[(&str, &str)], objects: &[(&str, &str)]) -> SegmentationConfig {
        let table = |t: &[(&str, &str)]| {
            t.iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        };
        SegmentationConfig {
            name: None,
            file: "s.onnx".into(),
            input: Default::default(),
            output: None,
            output_layout: Default::default(),
            terrains: table(terrains),
            objects: table(objects),
        }
    }

    #[test]
    fn first_model_wins_terrain_and_objects_are_joined() {
        let ids: BTreeMap<String, u8> = [("road".to_string(), 1), ("grass".to_string(), 2)].into();
        let mut m = Merged::new(3);
        let a = ClassMap {
            classes: vec![0, 9, 1],
            num_classes: None,
        };
        m.add_segmentation(&seg(&[("0", "road")], &[("1", "car")]), &a, &ids);
        assert_eq!(m.terrain, vec![1, UNKNOWN_TERRAIN, UNKNOWN_TERRAIN]);
        let b = ClassMap {
            classes: vec![3, 3, 0],
            num_classes: None,
        };
        m.add_segmentation(&seg(&[("3", "grass")], &[("0", "car")]), &b, &ids);
        assert_eq!(
            m.terrain,
            vec![1, 2, UNKNOWN_TERRAIN],
            "only unknown pixels change"
        );
        assert_eq!(m.objects["car"], vec![false, false, true]);
    }
}
