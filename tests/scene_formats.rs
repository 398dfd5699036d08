//! The small file-format readers: `.npy` arrays and the calibration YAML subset.

use synapse::scene::lidar::{parse_intrinsics, parse_scan, Extrinsics};
use synapse::scene::npy::{parse_npy, write_npy};
use synapse::scene::yaml::{parse_yaml, Yaml};

fn npy_bytes(descr: &str, fortran: bool, shape: &str, body: &[u8]) -> Vec<u8> {
    let header = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}\n",
        if fortran { "True" } else { "False" }
    );
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(body);
    out
}

#[test]
fn npy_round_trips_and_reads_other_layouts() {
    let data: Vec<f32> = (0..6).map(|i| i as f32 * 0.5).collect();
    let a = parse_npy(&write_npy(2, 3, &data)).unwrap();
    assert_eq!((a.rows, a.cols, a.data.clone()), (2, 3, data.clone()));

    let f8: Vec<u8> = data
        .iter()
        .flat_map(|&v| (v as f64).to_le_bytes())
        .collect();
    assert_eq!(
        parse_npy(&npy_bytes("<f8", false, "(2, 3)", &f8))
            .unwrap()
            .data,
        data
    );

    let be: Vec<u8> = data.iter().flat_map(|&v| v.to_be_bytes()).collect();
    assert_eq!(
        parse_npy(&npy_bytes(">f4", false, "(2, 3)", &be))
            .unwrap()
            .data,
        data
    );

    // Fortran order stores columns first: [0, 1.5, 0.5, 2, 1, 2.5] is the same 2×3 array.
    let fortran: Vec<u8> = [0.0f32, 1.5, 0.5, 2.0, 1.0, 2.5]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    assert_eq!(
        parse_npy(&npy_bytes("<f4", true, "(2, 3)", &fortran))
            .unwrap()
            .data,
        data
    );
}

#[test]
fn npy_errors_are_messages() {
    assert!(parse_npy(b"not numpy").is_err());
    assert!(parse_npy(&npy_bytes("<i4", false, "(1, 1)", &[0; 4]))
        .unwrap_err()
        .contains("dtype"));
    assert!(parse_npy(&npy_bytes("<f4", false, "(4,)", &[0; 16]))
        .unwrap_err()
        .contains("2-D"));
    assert!(parse_npy(&npy_bytes("<f4", false, "(2, 2)", &[0; 8]))
        .unwrap_err()
        .contains("truncated"));
    let mut huge = npy_bytes("<f4", false, "(2, 2)", &[]);
    huge[8] = 0xff;
    huge[9] = 0xff;
    assert!(parse_npy(&huge).is_err());
}

const INTRINSICS: &str = "# a comment\ncamera_matrix:\n- - 500.0\n  - 0.0\n  - 320.5\n- - 0.0\n  - 510.0\n  - 240.25\n- - 0.0\n  - 0.0\n  - 1.0\ndist_coeffs:\n- 0.0\nheight: 480\nwidth: 640\n";

const EXTRINSICS: &str = r#"# Distances in cms, angles in degrees
T12:
  T1:
    X: 10
    Y: 0
    Z: 50

T23:
  R1:
    axis: "Y"
    alpha: 0.0
  R2: # camera axes
    - [0, -1, 0, 0]
    - [0, 0, -1, 0]
    - [1, 0, 0, 0]
    - [0, 0, 0, 1]
"#;

#[test]
fn calibration_yaml_parses() {
    let (k, size) = parse_intrinsics(INTRINSICS).unwrap();
    assert_eq!((k.fx, k.fy, k.cx, k.cy), (500.0, 510.0, 320.5, 240.25));
    assert_eq!(size, Some((640, 480)));

    let ext = Extrinsics::parse(EXTRINSICS).unwrap();
    assert_eq!(ext.translation, [0.1, 0.0, 0.5]);
    // A point 5 m ahead of the camera at its height lands on the optical axis.
    let c = ext.to_camera([5.1, 0.0, 0.5]);
    assert!(
        (c[0]).abs() < 1e-6 && (c[1]).abs() < 1e-6 && (c[2] - 5.0).abs() < 1e-6,
        "{c:?}"
    );
    // A point to the left (+y) is to the camera's left (negative x); above is negative y.
    let c = ext.to_camera([5.1, 1.0, 1.5]);
    assert!(c[0] < 0.0 && c[1] < 0.0);
}

#[test]
fn a_frame_rotation_pitches_the_camera_down() {
    let pitched = EXTRINSICS.replace("alpha: 0.0", "alpha: 10.0");
    let ext = Extrinsics::parse(&pitched).unwrap();
    // A ground point 10° below the horizontal, seen by a camera pitched down by 10°, is on axis.
    let d = 3.0f32;
    let p = [
        0.1 + d * 10f32.to_radians().cos(),
        0.0,
        0.5 - d * 10f32.to_radians().sin(),
    ];
    let c = ext.to_camera(p);
    assert!(c[1].abs() < 1e-4 && (c[2] - d).abs() < 1e-4, "{c:?}");
}

#[test]
fn yaml_subset_and_its_errors() {
    let doc =
        parse_yaml("a:\n  b: 'x: y'  # not a key\n  c: [1, 2, 3]\nlist:\n  - k: 1\n  - k: 2\n")
            .unwrap();
    assert_eq!(
        doc.get("a").and_then(|a| a.get("b")).and_then(Yaml::as_str),
        Some("x: y")
    );
    assert_eq!(
        doc.get("a")
            .and_then(|a| a.get("c"))
            .and_then(Yaml::as_numbers),
        Some(vec![1.0, 2.0, 3.0])
    );
    let list = doc.get("list").and_then(Yaml::as_list).unwrap();
    assert_eq!(list[1].get("k").and_then(Yaml::as_f64), Some(2.0));
    assert!(parse_yaml("a:\n\tb: 1\n").unwrap_err().contains("line 2"));
    assert!(parse_yaml("a: &anchor 1\n")
        .unwrap_err()
        .contains("does not support"));
    assert!(parse_yaml("a: {b: 1}\n").is_err());
    assert!(parse_yaml("a: 1\n    b: 2\n").is_err());
    assert!(Extrinsics::parse("T12:\n  T1:\n    X: 1\n").is_err());
    assert!(parse_intrinsics("camera_matrix: [1, 2]\n").is_err());
}

#[test]
fn scans_must_be_whole_records() {
    let mut bytes = Vec::new();
    for v in [1.0f32, 2.0, 3.0, 7.0, f32::NAN, 0.0, 0.0, 1.0] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let points = parse_scan(&bytes).unwrap();
    assert_eq!(points.len(), 1, "non-finite points are dropped");
    assert_eq!(points[0].xyz, [1.0, 2.0, 3.0]);
    assert!(parse_scan(&bytes[..15]).is_err());
}
