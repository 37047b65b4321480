//! Where the built-in face's vertices go and how they are joined.
//!
//! One half (x ≥ 0) is a feature-aligned grid: *key rows* follow anatomical
//! lines (jaw line, lip borders, mouth line, subnasale, nose tip, eye line,
//! brows, hairline …) and *key columns* pass through the midline, Cupid's bow,
//! nose wing, inner eye corner, mouth corner, pupil and outer eye corner, then
//! wrap round to the ear. Every level of detail subdivides each key interval
//! into `k` parts, so key nodes — and with them every landmark — exist at every
//! LOD. The mouth line and the eye line are *slits*: between the corners each
//! node has an upper and a lower vertex, so the lids open and the lips part
//! when the jaw turns. A fan closes each eye socket behind the eyeball and a
//! small bag closes the mouth cavity. The other half is the exact mirror image,
//! sharing the midline vertices (thesis §3.3).
//!
//! This module builds positions and triangles only; labels live in `labels`.

use super::curve::lerp;
use super::shape::{self, CH_X, EN_X, EX_X, PUPIL_X};
use glam::Vec3;

/// A key column: a fixed x on the face front, a fraction of the way (in the
/// shell's lateral parameter) from the outer eye corner column to the ear, or
/// a fraction of the way from the ear round the back to the posterior midline.
#[derive(Clone, Copy)]
enum KeyCol {
    X(f32),
    Side(f32),
    Back(f32),
}

const KEY_COLS: [KeyCol; 16] = [
    KeyCol::X(0.0),
    KeyCol::X(0.55),
    KeyCol::X(1.0),
    KeyCol::X(EN_X),
    KeyCol::X(CH_X),
    KeyCol::X(PUPIL_X),
    KeyCol::X(3.95),
    KeyCol::X(EX_X),
    KeyCol::Side(0.22),
    KeyCol::Side(0.58),
    KeyCol::Side(0.82),
    KeyCol::Side(1.0),
    KeyCol::Back(0.12),
    KeyCol::Back(0.4),
    KeyCol::Back(0.7),
    KeyCol::Back(1.0),
];

/// Key column indices used by labels and landmarks.
pub(crate) mod col {
    pub const MID: usize = 0;
    pub const BOW: usize = 1;
    pub const NOSE_SIDE: usize = 2;
    pub const EN: usize = 3;
    pub const CH: usize = 4;
    pub const PUPIL: usize = 5;
    pub const EX: usize = 7;
    pub const SIDE1: usize = 8;
    pub const SIDE2: usize = 9;
    pub const SIDE3: usize = 10;
    pub const EAR: usize = 11;
    /// The posterior midline, shared by the halves like the front one.
    pub const BACK_MID: usize = 15;
}

/// Key row indices, bottom to top.
pub(crate) mod row {
    pub const NECK_BOTTOM: usize = 0;
    pub const NECK: usize = 1;
    pub const THROAT: usize = 2;
    pub const SUBMENTAL: usize = 3;
    pub const JAW: usize = 4;
    pub const CHIN: usize = 5;
    pub const SULCUS: usize = 6;
    pub const LOWER_LIP: usize = 7;
    pub const MOUTH: usize = 8;
    pub const UPPER_LIP: usize = 9;
    pub const PHILTRUM: usize = 10;
    pub const SUBNASALE: usize = 11;
    pub const NOSE_TIP: usize = 12;
    pub const NOSE_LOW: usize = 13;
    pub const NOSE_MID: usize = 14;
    pub const LOWER_LID: usize = 15;
    pub const EYE: usize = 16;
    pub const UPPER_LID: usize = 17;
    pub const BROW_LOW: usize = 18;
    pub const BROW: usize = 19;
    pub const FOREHEAD_LOW: usize = 20;
    pub const FOREHEAD: usize = 21;
    pub const HAIRLINE: usize = 22;
    pub const TOP: usize = 23;
    /// Two rings of the crown (24, 25) lie between the top row and the
    /// ridge (26, the last) that closes the head, shared by the halves.
    pub const COUNT: usize = 27;
}

/// How far (0 top row … 1 the closing ridge) each crown ring climbs.
const CROWN_T: [f32; 4] = [0.0, 0.4, 0.75, 1.0];

/// Height of face key row `r` at abscissa `x`; `upper` picks the upper side of
/// a slit row.
fn face_row_y(r: usize, x: f32, upper: bool) -> f32 {
    use row::*;
    let jaw = shape::jaw_line_y(x);
    match r {
        JAW => jaw,
        CHIN => lerp(jaw, shape::lower_lip_y(x), 0.26),
        SULCUS => lerp(jaw, shape::lower_lip_y(x), 0.63),
        LOWER_LIP => shape::lower_lip_y(x),
        MOUTH => shape::mouth_y(x),
        UPPER_LIP => shape::upper_lip_y(x),
        PHILTRUM => -4.9,
        SUBNASALE => -4.3 + 0.15 * super::curve::bump((x - EN_X) / 0.7),
        NOSE_TIP => -3.75,
        NOSE_LOW => -3.0,
        NOSE_MID => -1.8,
        LOWER_LID => -0.9 + 0.1 * shape::eye_line_y(x),
        EYE => {
            let lid = shape::lid_opening(x, upper);
            shape::eye_line_y(x) + if upper { lid } else { -lid }
        }
        UPPER_LID => 0.95 + 0.5 * shape::eye_line_y(x),
        BROW_LOW => 1.55,
        BROW => 2.2,
        FOREHEAD_LOW => 3.4,
        FOREHEAD => 4.7,
        // The hairline and the mask's top edge arch down toward the temples.
        HAIRLINE => 6.6 - 0.8 * (x / 6.0).powi(2),
        TOP => 8.2 - 1.5 * (x / 6.0).powi(2),
        _ => unreachable!("not a face row: {r}"),
    }
}

/// Whether key row `r` is a slit at fractional key column `c` (strictly
/// between the corners; the mouth slit includes the midline).
pub(crate) fn is_slit(r: usize, c: f32) -> bool {
    (r == row::MOUTH && c < col::CH as f32)
        || (r == row::EYE && c > col::EN as f32 && c < col::EX as f32)
}

/// Everything `labels` needs to know about a half-face vertex.
#[derive(Clone, Copy, Debug)]
pub(crate) struct VertexInfo {
    /// Fractional key row and key column of the grid node (for extra vertices:
    /// of the place they belong to).
    pub row: f32,
    pub col: f32,
    /// On a slit: which side (`Some(true)` upper lid / upper lip).
    pub slit_upper: Option<bool>,
    pub kind: VertexKind,
    /// The shell's lateral parameter (0 midline … 1 ear).
    pub lateral: f32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum VertexKind {
    Skin,
    /// Apex of the eye socket fan, at the eyeball centre behind the pupil.
    EyeSocket,
    /// Back of the mouth cavity.
    MouthBack,
}

/// The half face (x ≥ 0): positions, triangles (CCW from outside), labels,
/// and which vertices lie on the midline.
pub(crate) struct HalfMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub info: Vec<VertexInfo>,
    pub on_midline: Vec<bool>,
    /// Subdivision factor of this LOD (key interval → `k` grid intervals).
    pub k: usize,
    /// Vertex id of refined node (i, j), lower/only side.
    node: Vec<u32>,
    /// Upper-side vertex id of slit nodes (same as `node` elsewhere).
    node_upper: Vec<u32>,
    cols: usize,
    pub eye_socket: u32,
}

impl HalfMesh {
    /// Vertex of key node (`r`, `c`); `upper` selects the upper side of a slit.
    pub fn key_vertex(&self, r: usize, c: usize, upper: bool) -> u32 {
        let idx = r * self.k * self.cols + c * self.k;
        if upper {
            self.node_upper[idx]
        } else {
            self.node[idx]
        }
    }
}

/// Position and lateral parameter of the grid node at fractional key row `ri`
/// and key column `cj`.
fn node_point(ri: f32, cj: f32, upper: bool) -> (Vec3, f32) {
    if cj > col::EAR as f32 {
        return back_node(ri, cj);
    }
    if ri < row::JAW as f32 {
        let (jaw, a) = node_point(row::JAW as f32, cj, false);
        if ri >= row::THROAT as f32 {
            let w = (row::JAW as f32 - ri) / (row::JAW - row::THROAT) as f32;
            return (shape::under_chin(jaw, a, w), a);
        }
        let y = if ri >= row::NECK as f32 {
            lerp(-13.3, shape::throat_y(), ri - row::NECK as f32)
        } else {
            lerp(-14.5, -13.3, ri)
        };
        return (shape::neck_point(a, y), a);
    }
    let r0 = ri.floor() as usize;
    let t = ri - r0 as f32;
    let r1 = (r0 + 1).min(row::COUNT - 1);
    // A slit row seen from the interval above uses its upper side.
    let row_y = |x: f32| -> f32 {
        if t == 0.0 {
            face_row_y(r0, x, upper)
        } else {
            lerp(face_row_y(r0, x, true), face_row_y(r1, x, false), t)
        }
    };
    let c0 = cj.floor() as usize;
    let s = cj - c0 as f32;
    let key_x = |c: usize| match KEY_COLS[c] {
        KeyCol::X(x) => x,
        KeyCol::Side(_) | KeyCol::Back(_) => EX_X,
    };
    if cj <= col::EX as f32 {
        let x = if s == 0.0 {
            key_x(c0)
        } else {
            lerp(key_x(c0), key_x(c0 + 1), s)
        };
        let y = row_y(x);
        let a = shape::a_for_x(x, y);
        return (shape::face_point(a, y), a);
    }
    let frac = |c: usize| match KEY_COLS[c] {
        KeyCol::Side(f) => f,
        KeyCol::X(_) | KeyCol::Back(_) => 0.0,
    };
    let f = if s == 0.0 {
        frac(c0)
    } else {
        lerp(frac(c0), frac(c0 + 1), s)
    };
    let mut y = row_y(EX_X);
    let mut a = 0.0;
    for _ in 0..6 {
        let a_last = shape::a_for_x(EX_X, row_y(EX_X));
        a = lerp(a_last, 1.0, f);
        let x = shape::shell(a, y).0;
        y = row_y(x);
    }
    (shape::face_point(a, y), a)
}

/// Interpolates a per-key-column value at fractional column `cj`.
fn key_fraction(cj: f32, of: impl Fn(KeyCol) -> f32) -> f32 {
    let c0 = (cj.floor() as usize).min(KEY_COLS.len() - 1);
    let s = cj - c0 as f32;
    if s == 0.0 {
        return of(KEY_COLS[c0]);
    }
    lerp(of(KEY_COLS[c0]), of(KEY_COLS[c0 + 1]), s)
}

/// A node behind the ear: the row's ear-edge point carried round the back.
fn back_node(ri: f32, cj: f32) -> (Vec3, f32) {
    let (edge, _) = node_point(ri, col::EAR as f32, false);
    let f = key_fraction(cj, |c| match c {
        KeyCol::Back(f) => f,
        _ => 0.0,
    });
    (shape::back_point(edge, f), 1.0 + f)
}

/// Where each column of the top ring ends on the crown's ridge: the ring's
/// arc length from the front midline, as a share of the half ring's.
struct RidgeTable {
    /// (fractional key column, share of the arc length), by column.
    share: Vec<(f32, f32)>,
}

impl RidgeTable {
    fn new() -> RidgeTable {
        let steps = col::BACK_MID * 16;
        let mut share = Vec::with_capacity(steps + 1);
        let mut last = node_point(row::TOP as f32, 0.0, false).0;
        let mut length = 0.0;
        for s in 0..=steps {
            let cj = s as f32 / 16.0;
            let p = node_point(row::TOP as f32, cj, false).0;
            length += p.distance(last);
            last = p;
            share.push((cj, length));
        }
        let total = length.max(1e-6);
        for e in &mut share {
            e.1 /= total;
        }
        RidgeTable { share }
    }

    /// The ridge depth of fractional column `cj`.
    fn ridge_z(&self, cj: f32) -> f32 {
        let i = self
            .share
            .partition_point(|e| e.0 < cj)
            .min(self.share.len() - 1);
        let s = if i == 0 {
            0.0
        } else {
            let (a, b) = (self.share[i - 1], self.share[i]);
            lerp(a.1, b.1, (cj - a.0) / (b.0 - a.0).max(1e-6))
        };
        shape::VERTEX.z + shape::RIDGE_HALF * (1.0 - 2.0 * s)
    }
}

/// A node of the crown: the top row's point carried up to the ridge.
fn crown_node(ri: f32, cj: f32, ridge: &RidgeTable) -> (Vec3, f32) {
    let (p0, a) = node_point(row::TOP as f32, cj, false);
    let (below, _) = node_point(row::TOP as f32 - 0.25, cj, false);
    let up = (p0 - below).normalize_or(Vec3::Y);
    let r = ri - row::TOP as f32;
    let r0 = (r.floor() as usize).min(CROWN_T.len() - 2);
    let t = lerp(CROWN_T[r0], CROWN_T[r0 + 1], r - r0 as f32);
    (shape::crown_point(p0, up, ridge.ridge_z(cj), t), a)
}

#[derive(Default)]
struct Builder {
    positions: Vec<Vec3>,
    info: Vec<VertexInfo>,
    on_midline: Vec<bool>,
}

impl Builder {
    /// Adds a vertex; `mid` puts it on the midline the halves share.
    fn push(&mut self, p: Vec3, vi: VertexInfo, mid: bool) -> u32 {
        self.positions
            .push(if mid { Vec3::new(0.0, p.y, p.z) } else { p });
        self.info.push(vi);
        self.on_midline.push(mid);
        (self.positions.len() - 1) as u32
    }
}

/// Builds the half face subdivided `k` times per key interval.
pub(crate) fn build_half(k: usize) -> HalfMesh {
    let rows = (row::COUNT - 1) * k + 1;
    let cols = (KEY_COLS.len() - 1) * k + 1;
    let mut bld = Builder::default();
    let ridge = RidgeTable::new();
    let mut node = vec![0u32; rows * cols];
    let mut node_upper = vec![0u32; rows * cols];
    for i in 0..rows {
        let ri = i as f32 / k as f32;
        for j in 0..cols {
            let cj = j as f32 / k as f32;
            let key_row = (i % k == 0).then_some(i / k);
            let slit = key_row.is_some_and(|r| r >= row::JAW && is_slit(r, cj));
            let (p, a) = if ri > row::TOP as f32 {
                crown_node(ri, cj, &ridge)
            } else {
                node_point(ri, cj, false)
            };
            let vi = VertexInfo {
                row: ri,
                col: cj,
                slit_upper: slit.then_some(false),
                kind: VertexKind::Skin,
                lateral: a,
            };
            let on_midline = j == 0 || j == col::BACK_MID * k || i == rows - 1;
            let id = bld.push(p, vi, on_midline);
            node[i * cols + j] = id;
            node_upper[i * cols + j] = if slit {
                let (pu, au) = node_point(ri, cj, true);
                let vu = VertexInfo {
                    slit_upper: Some(true),
                    lateral: au,
                    ..vi
                };
                bld.push(pu, vu, j == 0)
            } else {
                id
            };
        }
    }
    let mut triangles = Vec::new();
    let at = |i: usize, j: usize, upper: bool| -> u32 {
        if upper {
            node_upper[i * cols + j]
        } else {
            node[i * cols + j]
        }
    };
    for i in 0..rows - 1 {
        for j in 0..cols - 1 {
            // The cell's bottom edge is the upper side of a slit row, its top
            // edge the lower side.
            let a = at(i, j, true);
            let b = at(i, j + 1, true);
            let c = at(i + 1, j + 1, false);
            let d = at(i + 1, j, false);
            let len =
                |u: u32, v: u32| bld.positions[u as usize].distance(bld.positions[v as usize]);
            if len(a, c) <= len(b, d) {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            }
        }
    }

    // Eye socket: fan from the lid margins to a vertex at the eyeball centre.
    let eye_row = row::EYE * k;
    let (en_j, ex_j) = (col::EN * k, col::EX * k);
    let socket_info = VertexInfo {
        row: row::EYE as f32,
        col: col::PUPIL as f32,
        slit_upper: None,
        kind: VertexKind::EyeSocket,
        lateral: 0.0,
    };
    let eye_socket = bld.push(shape::EYE_CENTER, socket_info, false);
    for j in en_j..ex_j {
        let (l0, l1) = (at(eye_row, j, false), at(eye_row, j + 1, false));
        triangles.push([l0, l1, eye_socket]);
        let (u0, u1) = (at(eye_row, j, true), at(eye_row, j + 1, true));
        triangles.push([u1, u0, eye_socket]);
    }

    // Mouth cavity: a back row behind the mouth line, joined to both lips.
    let mouth_row = row::MOUTH * k;
    let ch_j = col::CH * k;
    let mut back = Vec::with_capacity(ch_j + 1);
    for j in 0..ch_j {
        let lip = bld.positions[at(mouth_row, j, false) as usize];
        let p = Vec3::new(
            lip.x * 0.95,
            lip.y,
            lip.z - 1.6 + 0.6 * (lip.x / CH_X).powi(2),
        );
        let vi = VertexInfo {
            row: row::MOUTH as f32,
            col: j as f32 / k as f32,
            slit_upper: None,
            kind: VertexKind::MouthBack,
            lateral: 0.0,
        };
        back.push(bld.push(p, vi, j == 0));
    }
    back.push(at(mouth_row, ch_j, false));
    for j in 0..ch_j {
        let (u0, u1) = (at(mouth_row, j, true), at(mouth_row, j + 1, true));
        let (l0, l1) = (at(mouth_row, j, false), at(mouth_row, j + 1, false));
        let (b0, b1) = (back[j], back[j + 1]);
        triangles.push([u1, u0, b0]);
        triangles.push([l0, b1, b0]);
        if j + 1 < ch_j {
            triangles.push([u1, b0, b1]);
            triangles.push([l0, l1, b1]);
        }
    }

    HalfMesh {
        positions: bld.positions,
        triangles,
        info: bld.info,
        on_midline: bld.on_midline,
        k,
        node,
        node_upper,
        cols,
        eye_socket,
    }
}
