//! Colours: distinct, colour-blind friendly colours for patches (the Okabe–Ito set, then Paul
//! Tol's muted set), the paper's blue and green for the U and V families, and marks for
//! singularities. Pure functions of their arguments; no colour maps for continuous values.

use crate::mesh::Family;

/// Okabe & Ito's colour-blind safe colours without black, then Tol's muted scheme.
const PATCH: [[u8; 3]; 16] = [
    [0xE6, 0x9F, 0x00], // orange
    [0x56, 0xB4, 0xE9], // sky blue
    [0x00, 0x9E, 0x73], // bluish green
    [0xF0, 0xE4, 0x42], // yellow
    [0x00, 0x72, 0xB2], // blue
    [0xD5, 0x5E, 0x00], // vermillion
    [0xCC, 0x79, 0xA7], // reddish purple
    [0x88, 0xCC, 0xEE], // cyan
    [0x88, 0x22, 0x55], // wine
    [0x44, 0xAA, 0x99], // teal
    [0xDD, 0xCC, 0x77], // sand
    [0x33, 0x22, 0x88], // indigo
    [0xCC, 0x66, 0x77], // rose
    [0x11, 0x77, 0x33], // green
    [0x99, 0x99, 0x33], // olive
    [0xAA, 0x44, 0x99], // purple
];

/// Number of patch colours before [`patch_color`] starts repeating hues (in lighter and darker
/// variants).
pub const PATCH_COLORS: usize = PATCH.len();

/// An opaque colour for patch `i`: the first [`PATCH_COLORS`] are distinct hues; after that the
/// same hues come back alternately lightened and darkened, so neighbouring indices still differ.
pub fn patch_color(i: usize) -> [u8; 4] {
    let [r, g, b] = PATCH[i % PATCH.len()];
    let round = i / PATCH.len();
    let mix = |c: u8| -> u8 {
        let c = c as f64;
        let t = 0.35 * (1.0 - 0.5f64.powi(round.div_ceil(2) as i32));
        let v = if round % 2 == 1 { c + (255.0 - c) * t * 1.5 } else { c * (1.0 - t) };
        v.round().clamp(0.0, 255.0) as u8
    };
    [mix(r), mix(g), mix(b), 255]
}

/// The paper's colours for the two strip families: U blue, V green.
pub fn family_color(family: Family) -> [u8; 4] {
    match family {
        Family::U => [0x1F, 0x5F, 0xBF, 255],
        Family::V => [0x2E, 0x9E, 0x4F, 255],
    }
}

/// A mark for a singular vertex of `valence`: D2 vermillion, D6 reddish purple, D8 black, other
/// valences grey.
pub fn singularity_color(valence: usize) -> [u8; 4] {
    match valence {
        2 => [0xD5, 0x5E, 0x00, 255],
        6 => [0xCC, 0x79, 0xA7, 255],
        8 => [0x00, 0x00, 0x00, 255],
        _ => [0x80, 0x80, 0x80, 255],
    }
}

/// A neutral light grey for surfaces drawn without data.
pub const SURFACE: [u8; 4] = [0xD8, 0xD8, 0xD2, 255];
/// Dark grey for mesh edges.
pub const EDGE: [u8; 4] = [0x30, 0x30, 0x30, 255];
/// Red for cuts.
pub const CUT: [u8; 4] = [0xC0, 0x10, 0x20, 255];
