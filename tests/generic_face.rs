//! The built-in generic face: proportions against adult norms, mesh quality,
//! exact mirror symmetry, labels, muscles, jaw and eyes, at every LOD.

mod common;
use common::builtin::{fp, lm, models};

use glam::Vec3;
use mimic::face::generic::{builtin, Lod};
use mimic::face::{FaceModel, Region};
use mimic::muscle::{FalloffLaw, Muscle};
use mimic::proto::feature::MODEL_FEATURES;
use std::collections::HashMap;

#[test]
fn every_lod_is_valid_and_about_the_promised_size() {
    for (lod, m) in models() {
        m.validate().unwrap_or_else(|e| panic!("{lod}: {e}"));
        let n = m.vertex_count();
        let (lo, hi) = match lod {
            Lod::Base => (700, 950),
            Lod::Medium => (2700, 3700),
            Lod::High => (11_000, 14_000),
        };
        assert!((lo..=hi).contains(&n), "{lod}: {n} vertices");
        assert_eq!(m.units, "cm");
        assert_eq!(m.falloff, FalloffLaw::Geoface);
        assert!(m.uvs.is_none());
    }
}

#[test]
fn lod_names_parse_and_print() {
    for (s, l) in [
        ("base", Lod::Base),
        ("500", Lod::Base),
        ("medium", Lod::Medium),
        ("2k", Lod::Medium),
        ("high", Lod::High),
        ("8K", Lod::High),
    ] {
        assert_eq!(s.parse::<Lod>().unwrap(), l);
    }
    for l in Lod::ALL {
        assert_eq!(l.to_string().parse::<Lod>().unwrap(), l);
    }
    assert!("huge".parse::<Lod>().is_err());
}

/// Adult means, averaged over men and women, in cm. Sources: L. G. Farkas,
/// *Anthropometry of the Head and Face*, 2nd ed. (Raven, 1994), North American
/// Caucasian adults; inter-pupil distance from N. A. Dodgson, "Variation and
/// extrema of human interpupillary distance", Proc. SPIE 5291 (2004), 63 mm.
const MOUTH_WIDTH_CH_CH: f32 = 5.2;
const NOSE_WIDTH_AL_AL: f32 = 3.3;
const INTER_PUPIL: f32 = 6.3;
const EYE_FISSURE_EX_EN: f32 = 3.1;
const INTERCANTHAL_EN_EN: f32 = 3.25;
const NOSE_LENGTH_N_SN: f32 = 5.3;
const NOSE_PROTRUSION_SN_PRN: f32 = 2.0;
const FACE_HEIGHT_N_GN: f32 = 11.7;
const FACE_WIDTH_ZY_ZY: f32 = 13.4;

fn within(what: &str, got: f32, norm: f32, tol: f32) {
    let rel = (got - norm) / norm;
    assert!(
        rel.abs() <= tol,
        "{what}: {got:.2} cm vs norm {norm:.2} cm ({:+.1}%)",
        rel * 100.0
    );
}

/// Nasion: the deepest midline point between the brows and the nose.
fn nasion(m: &FaceModel) -> Vec3 {
    let top = lm(m, "4.3").y + 2.0;
    let tip = lm(m, "9.12").y - 2.0;
    m.positions
        .iter()
        .zip(&m.regions)
        .filter(|(p, r)| {
            p.x == 0.0
                && p.z > 0.0
                && p.y > tip + 2.0
                && p.y < top - 2.0
                && **r != Region::UpperEyelid
        })
        .min_by(|a, b| a.0.z.total_cmp(&b.0.z))
        .map(|(p, _)| *p)
        .unwrap()
}

#[test]
fn proportions_match_adult_norms_within_ten_percent() {
    for (lod, m) in models() {
        let t = 0.10;
        let d = |a: &str, b: &str| lm(m, a).distance(lm(m, b));
        within(
            &format!("{lod} mouth ch–ch"),
            d("8.3", "8.4"),
            MOUTH_WIDTH_CH_CH,
            t,
        );
        within(
            &format!("{lod} nose al–al"),
            d("9.1", "9.2"),
            NOSE_WIDTH_AL_AL,
            t,
        );
        let ipd = m.eyes[0].center.distance(m.eyes[1].center);
        within(&format!("{lod} inter-pupil"), ipd, INTER_PUPIL, t);
        within(
            &format!("{lod} pupil landmarks"),
            d("3.5", "3.6"),
            INTER_PUPIL,
            t,
        );
        within(
            &format!("{lod} eye ex–en left"),
            d("3.7", "3.11"),
            EYE_FISSURE_EX_EN,
            t,
        );
        within(
            &format!("{lod} eye ex–en right"),
            d("3.8", "3.12"),
            EYE_FISSURE_EX_EN,
            t,
        );
        within(
            &format!("{lod} en–en"),
            d("3.11", "3.12"),
            INTERCANTHAL_EN_EN,
            t,
        );
        let n = nasion(m);
        within(
            &format!("{lod} nose n–sn"),
            n.distance(lm(m, "9.15")),
            NOSE_LENGTH_N_SN,
            t,
        );
        within(
            &format!("{lod} nose sn–prn"),
            d("9.15", "9.3"),
            NOSE_PROTRUSION_SN_PRN,
            t,
        );
        let height = n.distance(lm(m, "2.1"));
        within(&format!("{lod} face n–gn"), height, FACE_HEIGHT_N_GN, t);
        // Face width: the widest extent at cheekbone height (the mask edge there
        // is at the zygomatic arch, just in front of the ears).
        let cheek_y = lm(m, "5.3").y;
        let width = m
            .positions
            .iter()
            .filter(|p| (p.y - cheek_y).abs() < 1.0 && p.z > 0.0)
            .map(|p| p.x.abs())
            .fold(0.0, f32::max)
            * 2.0;
        within(&format!("{lod} face zy–zy"), width, FACE_WIDTH_ZY_ZY, t);
        // The whole head (Farkas: g–op 19.2, eu–eu 14.9, v–gn 22.5 cm,
        // means of men and women; the model adds a thin hair shell).
        let (lo, hi) = m.bounds();
        let brow_y = lm(m, "4.3").y;
        let glabella = m
            .positions
            .iter()
            .filter(|p| p.x == 0.0 && (p.y - brow_y).abs() < 1.0)
            .map(|p| p.z)
            .fold(f32::MIN, f32::max);
        within(&format!("{lod} head length g–op"), glabella - lo.z, 19.2, t);
        let breadth = m
            .positions
            .iter()
            .filter(|p| p.y > lm(m, "10.1").y && p.z < 0.0)
            .map(|p| p.x.abs())
            .fold(0.0, f32::max)
            * 2.0;
        within(&format!("{lod} head breadth eu–eu"), breadth, 14.9, t);
        within(
            &format!("{lod} head height v–gn"),
            hi.y - lm(m, "2.1").y,
            22.5,
            t,
        );
        within(
            &format!("{lod} n–gn / zy–zy"),
            height / width,
            FACE_HEIGHT_N_GN / FACE_WIDTH_ZY_ZY,
            t,
        );
    }
}

#[test]
fn triangles_are_neither_degenerate_nor_flipped() {
    for (lod, m) in models() {
        let p = &m.positions;
        // Consistent orientation: an edge shared by two triangles is walked in
        // opposite directions, and no edge is used more than twice.
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for (t, tri) in m.triangles.iter().enumerate() {
            let [a, b, c] = tri.map(|v| p[v as usize]);
            let n = (b - a).cross(c - a);
            let longest = (b - a).length().max((c - b).length()).max((a - c).length());
            // The thinnest are at the ends of the crown's closing ridge (≈ 1.6°).
            assert!(
                n.length() > 0.025 * longest * longest,
                "{lod}: triangle {t} {tri:?} is degenerate"
            );
            for (u, v) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                assert!(
                    directed.insert((u, v), t).is_none(),
                    "{lod}: edge {u}->{v} twice"
                );
            }
        }
        for (u, v) in directed.keys() {
            assert!(u != v);
        }
        // Outward: almost every triangle faces away from a point inside the head.
        let inside = Vec3::new(0.0, -2.0, 1.0);
        let outward = m
            .triangles
            .iter()
            .filter(|tri| {
                let [a, b, c] = tri.map(|v| p[v as usize]);
                (b - a).cross(c - a).dot((a + b + c) / 3.0 - inside) > 0.0
            })
            .count();
        let share = outward as f32 / m.triangles.len() as f32;
        assert!(
            share > 0.95,
            "{lod}: only {:.1}% face outward",
            share * 100.0
        );
        // And the key surfaces face the right way.
        let normal_at = |v: u32| -> Vec3 {
            let mut n = Vec3::ZERO;
            for tri in &m.triangles {
                if tri.contains(&v) {
                    let [a, b, c] = tri.map(|i| p[i as usize]);
                    n += (b - a).cross(c - a);
                }
            }
            n.normalize()
        };
        for (f, dir, min) in [
            ("9.3", Vec3::Z, 0.5),
            ("11.1", Vec3::Z, 0.7),
            ("2.10", Vec3::Z, 0.5),
            ("5.1", Vec3::Z, 0.5),
            ("10.1", Vec3::X, 0.5),
            ("10.2", -Vec3::X, 0.5),
            ("throat", Vec3::Z, 0.3),
        ] {
            let n = normal_at(m.landmarks[&fp(f)]);
            assert!(n.dot(dir) > min, "{lod}: normal at {f} is {n}");
        }
    }
}

#[test]
fn halves_are_exact_mirror_images() {
    for (lod, m) in models() {
        let mirror = m.mirror.as_ref().expect("built symmetric");
        for (v, &w) in mirror.iter().enumerate() {
            let (p, q) = (m.positions[v], m.positions[w as usize]);
            assert_eq!(q, Vec3::new(-p.x, p.y, p.z), "{lod}: vertex {v}");
            assert_eq!(mirror[w as usize] as usize, v, "{lod}: not an involution");
            assert_eq!(m.regions[v], m.regions[w as usize]);
            assert_eq!(m.jaw.weights[v], m.jaw.weights[w as usize]);
            if w as usize == v {
                assert_eq!(p.x, 0.0, "{lod}: self-mirrored vertex {v} off the midline");
            }
        }
        let shared = mirror
            .iter()
            .enumerate()
            .filter(|(v, &w)| *v == w as usize)
            .count();
        assert!(
            shared > 10,
            "{lod}: halves share only {shared} midline vertices"
        );
        // The triangle set maps onto itself.
        let key = |t: [u32; 3]| {
            let mut k = t;
            let r = k.iter().position(|v| v == k.iter().min().unwrap()).unwrap();
            k.rotate_left(r);
            k
        };
        let set: std::collections::HashSet<_> = m.triangles.iter().map(|&t| key(t)).collect();
        for t in &m.triangles {
            let [a, b, c] = t.map(|v| mirror[v as usize]);
            assert!(
                set.contains(&key([b, a, c])),
                "{lod}: mirror of {t:?} missing"
            );
        }
        // Muscles come in exact mirror pairs.
        for pair in m.muscles.chunks(2) {
            let (Muscle::Linear(l), Muscle::Linear(r)) = (&pair[0], &pair[1]) else {
                panic!("linear muscles expected");
            };
            assert_eq!(r.head, l.head * Vec3::new(-1.0, 1.0, 1.0));
            assert_eq!(r.tail, l.tail * Vec3::new(-1.0, 1.0, 1.0));
            assert_eq!(
                (l.fall_start, l.fall_end, l.zone_deg),
                (r.fall_start, r.fall_end, r.zone_deg)
            );
        }
    }
}

/// Feature points on the subject's left (+x), right (−x) and the midline.
fn expected_side(id: &str) -> f32 {
    const LEFT: &[&str] = &[
        "2.11", "2.13", "3.1", "3.3", "3.5", "3.7", "3.11", "4.1", "4.3", "4.5", "5.1", "5.3",
        "8.3", "8.10", "9.1", "9.5", "10.1", "10.5", "11.3",
    ];
    const RIGHT: &[&str] = &[
        "2.12", "2.14", "3.2", "3.4", "3.6", "3.8", "3.12", "4.2", "4.4", "4.6", "5.2", "5.4",
        "8.4", "8.9", "9.2", "9.4", "10.2", "10.6", "11.2",
    ];
    if LEFT.contains(&id) {
        1.0
    } else if RIGHT.contains(&id) {
        -1.0
    } else {
        0.0
    }
}

#[test]
fn landmarks_exist_on_the_right_side_and_agree_across_lods() {
    let all = models();
    for (lod, m) in all {
        for id in MODEL_FEATURES {
            let p = m.landmark(*id).unwrap_or_else(|| panic!("{lod}: no {id}"));
            let side = expected_side(&id.to_string());
            if side == 0.0 {
                assert_eq!(p.x, 0.0, "{lod}: {id} should be on the midline");
            } else {
                assert!(p.x * side > 0.5, "{lod}: {id} on the wrong side ({p})");
            }
            let base = all[0].1.landmark(*id).unwrap();
            assert!(p.distance(base) < 1e-4, "{lod}: {id} moved between LODs");
        }
        // Vertical order of the face, top to bottom.
        let order = [
            "11.4", "11.1", "4.3", "3.1", "3.5", "3.3", "9.3", "9.15", "8.1", "2.2",
        ];
        for w in order.windows(2) {
            assert!(
                lm(m, w[0]).y > lm(m, w[1]).y,
                "{lod}: {} not above {}",
                w[0],
                w[1]
            );
        }
        for w in ["2.3", "8.2", "2.10", "2.1", "throat"].windows(2) {
            assert!(
                lm(m, w[0]).y > lm(m, w[1]).y,
                "{lod}: {} not above {}",
                w[0],
                w[1]
            );
        }
        assert!(lm(m, "9.3").z > lm(m, "8.1").z && lm(m, "9.3").z > lm(m, "2.10").z);
        assert!(
            lm(m, "3.7").x > lm(m, "3.11").x,
            "3.7 is the outer left corner"
        );
        // Left/right FDP pairs (subject's left first) are exact mirror images.
        let mirror = m.mirror.as_ref().unwrap();
        for (l, r) in [
            ("2.11", "2.12"),
            ("2.13", "2.14"),
            ("3.1", "3.2"),
            ("3.3", "3.4"),
            ("3.5", "3.6"),
            ("3.7", "3.8"),
            ("3.11", "3.12"),
            ("4.1", "4.2"),
            ("4.3", "4.4"),
            ("4.5", "4.6"),
            ("5.1", "5.2"),
            ("5.3", "5.4"),
            ("8.3", "8.4"),
            ("8.10", "8.9"),
            ("9.1", "9.2"),
            ("9.5", "9.4"),
            ("10.1", "10.2"),
            ("10.5", "10.6"),
            ("11.3", "11.2"),
        ] {
            let (vl, vr) = (m.landmarks[&fp(l)], m.landmarks[&fp(r)]);
            assert_eq!(
                mirror[vl as usize], vr,
                "{lod}: {l} and {r} are not mirror images"
            );
        }
    }
}

#[test]
fn regions_label_the_parts_personalisation_deforms() {
    for (lod, m) in models() {
        let region = |f: &str| m.regions[m.landmarks[&fp(f)] as usize];
        for (f, r) in [
            ("8.1", Region::UpperLip),
            ("2.2", Region::UpperLip),
            ("8.3", Region::UpperLip),
            ("2.3", Region::LowerLip),
            ("8.2", Region::LowerLip),
            ("9.3", Region::NoseBottom),
            ("9.15", Region::NoseBottom),
            ("9.1", Region::NoseBottom),
            ("9.12", Region::NoseUpper),
            ("3.1", Region::UpperEyelid),
            ("3.3", Region::LowerEyelid),
            ("4.3", Region::Eyebrow),
            ("4.1", Region::Eyebrow),
            ("11.1", Region::Forehead),
            ("2.10", Region::Chin),
            ("2.1", Region::Chin),
            ("throat", Region::Throat),
            ("5.1", Region::Cheek),
            ("2.13", Region::Jaw),
            ("10.1", Region::Side),
        ] {
            assert_eq!(region(f), r, "{lod}: region of {f}");
        }
        let used: std::collections::HashSet<_> = m.regions.iter().collect();
        for r in Region::ALL {
            if r != Region::Other {
                assert!(used.contains(&r), "{lod}: no vertex labelled {r:?}");
            }
        }
        assert!(!used.contains(&Region::Other), "{lod}: unlabelled vertices");
    }
}

const WATERS_ORDER: [&str; 18] = [
    "Left_Zygomatic_Major",
    "Right_Zygomatic_Major",
    "Left_Angular_Depressor",
    "Right_Angular_Depressor",
    "Left_Frontalis_Inner",
    "Right_Frontalis_Inner",
    "Left_Frontalis_Major",
    "Right_Frontalis_Major",
    "Left_Frontalis_Outer",
    "Right_Frontalis_Outer",
    "Left_Labi_Nasi",
    "Right_Labi_Nasi",
    "Left_Inner_Labi_Nasi",
    "Right_Inner_Labi_Nasi",
    "Left_Lateral_Corigator",
    "Right_Lateral_Corigator",
    "Left_Secondary_Frontalis",
    "Right_Secondary_Frontalis",
];

#[test]
fn muscles_are_waters_eighteen_placed_on_the_face() {
    for (lod, m) in models() {
        let names: Vec<_> = m.muscles.iter().map(|mu| mu.name().to_string()).collect();
        assert_eq!(names, WATERS_ORDER, "{lod}");
        for mu in &m.muscles {
            let Muscle::Linear(l) = mu else {
                panic!("{lod}: {} is not linear", mu.name());
            };
            if l.name.starts_with("Left") {
                assert!(l.head.x > 0.0, "{lod}: {} head not at +x", l.name);
            }
            assert!(
                0.0 <= l.fall_start && l.fall_start < l.fall_end,
                "{}",
                l.name
            );
            assert!(l.zone_deg > 0.0 && l.zone_deg < 90.0);
            // Head and tail lie on (or just under) the skin.
            let nearest = |q: Vec3| {
                m.positions
                    .iter()
                    .map(|p| p.distance(q))
                    .fold(f32::INFINITY, f32::min)
            };
            let spacing = match lod {
                Lod::Base => 1.3,
                Lod::Medium => 0.8,
                Lod::High => 0.6,
            };
            assert!(
                nearest(l.head) < spacing,
                "{lod}: {} head off the skin",
                l.name
            );
            assert!(
                nearest(l.tail) < spacing,
                "{lod}: {} tail off the skin",
                l.name
            );
            // Its zone of influence (geoface law) holds skin vertices.
            let axis = (l.head - l.tail).normalize();
            let cos_zone = l.zone_deg.to_radians().cos();
            let moved = m
                .positions
                .iter()
                .filter(|p| {
                    let b = **p - l.tail;
                    let d = b.length();
                    d > 0.0 && d <= l.fall_end && b.dot(axis) / d >= cos_zone
                })
                .count();
            assert!(
                moved >= 4,
                "{lod}: {} reaches only {moved} vertices",
                l.name
            );
        }
    }
    // Anatomy: zygomatic heads at the mouth corners, tails up on the cheekbones;
    // frontalis tails above their heads; corrugator tails at the midline.
    let m = builtin(Lod::Base);
    let lin = |i: usize| match &m.muscles[i] {
        Muscle::Linear(l) => l.clone(),
        _ => unreachable!(),
    };
    let corner = lm(&m, "8.3");
    assert!(lin(0).head.distance(corner) < 0.6);
    assert!(lin(0).tail.y > lm(&m, "9.3").y && lin(0).tail.x > corner.x);
    assert!(lin(2).tail.y < corner.y - 2.0);
    for i in [4, 6, 8] {
        assert!(lin(i).tail.y > lin(i).head.y + 2.0);
        assert!(lin(i).head.y > lm(&m, "3.1").y);
    }
    assert!(lin(14).tail.x.abs() < 0.3 && lin(14).head.x > 1.0);
}

/// Rotates every vertex about the jaw axis by its weight (thesis jaw units).
fn open_jaw(m: &FaceModel, value: f32) -> Vec<Vec3> {
    let angle = value.min(m.jaw.max_value) * m.jaw.degrees_per_unit;
    m.positions
        .iter()
        .zip(&m.jaw.weights)
        .map(|(p, w)| {
            let q = glam::Quat::from_axis_angle(m.jaw.axis, (angle * w).to_radians());
            m.jaw.pivot + q * (*p - m.jaw.pivot)
        })
        .collect()
}

#[test]
fn opening_the_jaw_parts_the_lips() {
    for (lod, m) in models() {
        let (up, lo) = (m.landmarks[&fp("2.2")], m.landmarks[&fp("2.3")]);
        assert!(m.positions[up as usize].distance(m.positions[lo as usize]) < 0.05);
        let open = open_jaw(m, 4.0);
        let gap = open[up as usize].y - open[lo as usize].y;
        assert!(gap > 1.5 && gap < 5.0, "{lod}: gap {gap}");
        let total = m.jaw.degrees_per_unit * 4.0;
        assert!((20.0..=25.0).contains(&total), "{lod}: 4.0 opens {total}°");
        // Chin follows down, the upper lip, nose and eyes stay.
        let moved = |f: &str| open[m.landmarks[&fp(f)] as usize] - lm(m, f);
        assert!(moved("2.1").y < -2.0, "{lod}: chin did not drop");
        assert!(moved("throat").length() > 0.3, "{lod}: throat stays put");
        for f in ["8.1", "9.3", "3.1", "11.1"] {
            assert!(moved(f).length() < 1e-5, "{lod}: {f} moved with the jaw");
        }
        // Smooth weights: neighbours differ little.
        for tri in &m.triangles {
            for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                let dw = (m.jaw.weights[a as usize] - m.jaw.weights[b as usize]).abs();
                assert!(dw <= 0.55, "{lod}: weight jumps {dw} on edge {a}-{b}");
            }
        }
        assert!(m.jaw.weights.iter().all(|w| (0.0..=1.0).contains(w)));
    }
}

#[test]
fn eyes_sit_behind_the_lids() {
    for (lod, m) in models() {
        assert_eq!(m.eyes.len(), 2);
        assert!(m.eyes[0].center.x < 0.0 && m.eyes[1].center.x > 0.0);
        for (eye, pupil) in m.eyes.iter().zip(["3.6", "3.5"]) {
            let p = lm(m, pupil);
            assert!((p.x - eye.center.x).abs() < 1e-4 && (p.y - eye.center.y).abs() < 0.1);
            for (v, q) in m.positions.iter().enumerate() {
                let r = m.regions[v];
                let near = (q.x - eye.center.x).hypot(q.y - eye.center.y) < eye.radius;
                let lid = matches!(r, Region::UpperEyelid | Region::LowerEyelid);
                // The socket apex is the eyeball centre itself.
                if lid && near && q.distance(eye.center) > 1e-3 && q.z > eye.center.z {
                    let d = q.distance(eye.center);
                    assert!(d > eye.radius, "{lod}: lid vertex {v} inside the eyeball");
                }
            }
            // The lid margins hug the eyeball (no gap to see past it).
            for f in if eye.center.x > 0.0 {
                ["3.1", "3.3"]
            } else {
                ["3.2", "3.4"]
            } {
                let d = lm(m, f).distance(eye.center) - eye.radius;
                assert!((0.0..0.3).contains(&d), "{lod}: {f} {d} cm off the eyeball");
            }
            // The open fissure shows about the iris height (MPEG-4 neutral:
            // lids tangent to the iris).
            let (up, lo) = if eye.center.x > 0.0 {
                ("3.1", "3.3")
            } else {
                ("3.2", "3.4")
            };
            let fissure = lm(m, up).y - lm(m, lo).y;
            let iris = 2.0 * eye.radius * eye.iris_angle.sin();
            assert!(
                (fissure - iris).abs() < 0.2,
                "{lod}: fissure {fissure} vs iris {iris}"
            );
        }
    }
}

#[test]
fn expressions_cover_neutral_and_the_six_universal_ones() {
    let m = builtin(Lod::Base);
    for name in [
        "neutral",
        "happiness",
        "surprise",
        "fear",
        "anger",
        "sadness",
        "disgust",
    ] {
        let e = m.expression(name).unwrap_or_else(|| panic!("no {name}"));
        assert_eq!(e.contractions.len(), 18);
        assert!(e.contractions.iter().all(|c| (0.0..=4.0).contains(c)));
        assert!((0.0..=4.0).contains(&e.jaw));
        if name == "neutral" {
            assert!(e.contractions.iter().all(|&c| c == 0.0) && e.jaw == 0.0);
        } else {
            assert!(
                e.contractions.iter().any(|&c| c > 0.0),
                "{name} does nothing"
            );
        }
    }
    let zyg = |n: &str| m.expression(n).unwrap().contractions[0];
    assert!(zyg("happiness") > zyg("sadness"));
}

#[test]
fn dump_models_when_asked() {
    // `MIMIC_DUMP_DIR=/tmp/x cargo test --test generic_face dump` writes each
    // LOD as JSON (the model format's serde form) for previews.
    let Ok(dir) = std::env::var("MIMIC_DUMP_DIR") else {
        return;
    };
    for (lod, m) in models() {
        let path = format!("{dir}/builtin-{lod}.json");
        std::fs::write(&path, serde_json::to_string(&m).unwrap()).unwrap();
    }
}
