//! MPEG-4 `.fap` text files: each dialect of research/mpeg4-fba.md §7 built
//! inline, precise errors for damaged files, and write/read round trips.

use mimic::anim::fapfile::{
    parse_fap, parse_fap_with, write_fap, FapFileError, FapReadOptions, Timing,
};

/// A 68-value mask line with the given FAPs set.
fn mask(faps: &[usize]) -> String {
    (1..=68)
        .map(|i| if faps.contains(&i) { "1" } else { "0" })
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn xface_layout_with_header_and_comments() {
    let m = mask(&[3, 19, 48]);
    let text = format!(
        "# made by hand\n2.1 C:\\faps\\joy 25 3\n{m}\n0 100 -50 2000\n# mid-file comment\n\n{m}\n1 200 -60 2100\n{m}\n2 300 -70 2200\n"
    );
    let f = parse_fap(&text).unwrap();
    assert_eq!(f.version.as_deref(), Some("2.1"));
    assert_eq!(f.name.as_deref(), Some("C:\\faps\\joy"));
    assert_eq!(
        (f.fps, f.declared_frames, f.frames.len()),
        (25.0, Some(3), 3)
    );
    assert!(f.warnings.is_empty());
    assert_eq!(f.frames[2].number, 2);
    assert_eq!(f.frames[1].fap.get(3), 200.0);
    assert_eq!(f.frames[1].fap.get(19), -60.0);
    assert_eq!(f.frames[1].fap.get(48), 2100.0);
    assert_eq!(f.frames[1].fap.values.len(), 3);
}

#[test]
fn greta_java_five_token_header_and_69_value_mask() {
    let text = format!(
        "2.1 AU Interpolation_7.fap 25 1\n{} 0 \n0 10 20 30 40 ",
        mask(&[19, 20, 21, 22])
    );
    let f = parse_fap(&text).unwrap();
    assert_eq!(f.name.as_deref(), Some("AU Interpolation_7.fap"));
    assert_eq!(f.frames[0].fap.get(22), 40.0);
}

#[test]
fn no_header_crlf_tabs_and_decimal_values() {
    let m = mask(&[4, 5]).replace(' ', "\t");
    let text = format!("{m}\r\n7\t1.5\t-2.25\r\n{m}\r\n8\t3\t4\r\n");
    let f = parse_fap(&text).unwrap();
    assert_eq!(f.version, None);
    assert_eq!(f.fps, 25.0);
    assert_eq!(f.frames[0].number, 0, "re-based to the first frame");
    assert_eq!(f.frames[1].number, 1);
    assert_eq!(f.frames[0].fap.get(5), -2.25);
}

#[test]
fn value_lines_without_a_new_mask_reuse_the_previous_one() {
    let text = format!("2.1 x 25 3\n{}\n0 1 2\n1 3 4\n2 5 6\n", mask(&[31, 32]));
    let f = parse_fap(&text).unwrap();
    assert_eq!(f.frames.len(), 3);
    assert_eq!(f.frames[2].fap.get(32), 6.0);
}

#[test]
fn all_zero_value_line_after_a_full_mask_is_values() {
    // 68 set bits: the value line is 69 zeros, which also looks like a mask.
    let all: Vec<usize> = (3..=68).collect();
    let zeros = vec!["0"; 67].join(" ");
    let text = format!(
        "{}\n{zeros}\n{}\n1 {}\n",
        mask(&all),
        mask(&all),
        vec!["5"; 66].join(" ")
    );
    let f = parse_fap(&text).unwrap();
    assert_eq!(f.frames.len(), 2);
    assert_eq!(f.frames[1].fap.get(68), 5.0);
}

#[test]
fn high_level_faps_in_multi_and_single_value_forms() {
    let m = mask(&[1, 2, 3]);
    let multi = format!("2.1 v 25 1\n{m}\n0 4 7 40 0 1 50 6 13 0 0 120\n");
    let f = parse_fap(&multi).unwrap();
    let v = f.frames[0].fap.viseme.unwrap();
    assert_eq!((v.select1, v.select2, v.blend), (4, 7, 40));
    let e = f.frames[0].fap.expression.unwrap();
    assert_eq!(
        (e.select1, e.intensity1, e.select2, e.intensity2),
        (1, 50, 6, 13)
    );
    assert_eq!(f.frames[0].fap.get(3), 120.0);

    let single = format!("2.1 v 25 1\n{m}\n0 4 1 120\n");
    let f = parse_fap(&single).unwrap();
    assert_eq!(f.frames[0].fap.viseme.unwrap().select1, 4);
    assert_eq!(f.frames[0].fap.expression.unwrap().select1, 1);
    assert_eq!(f.frames[0].fap.get(3), 120.0);
}

#[test]
fn millisecond_timestamps_and_one_based_2_0_files() {
    let m = mask(&[3]);
    let text = format!("2.1 t 25 3\n{m}\n1000 1\n{m}\n1040 2\n{m}\n1080 3\n");
    let f = parse_fap(&text).unwrap();
    assert_eq!(f.timing, Timing::Milliseconds);
    assert_eq!(
        f.frames.iter().map(|f| f.number).collect::<Vec<_>>(),
        [0, 1, 2]
    );

    let v20 = format!("2.0 eyes.fap 2 2\n{m}\n1 1080\n{m}\n2 600\n");
    let f = parse_fap(&v20).unwrap();
    assert_eq!(f.frames[0].number, 0);
    assert_eq!(f.frames[0].fap.get(3), 1080.0, "standard units by default");
    let scaled = parse_fap_with(
        &v20,
        FapReadOptions {
            vreng_v20_scale: true,
        },
    )
    .unwrap();
    assert_eq!(scaled.frames[0].fap.get(3), 54.0);
}

#[test]
fn damaged_files_name_the_line_and_frame() {
    let m = mask(&[3, 4]);
    let e = parse_fap(&format!("2.1 x 25 2\n{m}\n0 1 2\n{m}\n1 1 x\n")).unwrap_err();
    assert!(
        matches!(
            e,
            FapFileError::Number {
                line: 5,
                column: 5,
                frame: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = parse_fap(&format!("2.1 x 25 2\n{m}\n0 1 2\n{m}\n1 1\n")).unwrap_err();
    assert!(
        matches!(
            e,
            FapFileError::ValueCount {
                line: 5,
                frame: 2,
                got: 1,
                single: 2,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("frame 2"));
    let e = parse_fap(&format!("2.1 x 25 2\n{m}\n5 1 2\n{m}\n4 1 2\n")).unwrap_err();
    assert!(
        matches!(
            e,
            FapFileError::Order {
                line: 5,
                frame: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = parse_fap("2.1 x 25 2\n0 1 2\n").unwrap_err();
    assert!(
        matches!(e, FapFileError::NoMask { line: 2, frame: 1 }),
        "{e}"
    );
    let short_mask = vec!["0"; 60].join(" ");
    let e = parse_fap(&format!("2.1 x 25 2\n{m}\n0 1 2\n{short_mask}\n1 1 2\n")).unwrap_err();
    assert!(
        matches!(
            e,
            FapFileError::Mask {
                line: 4,
                frame: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = parse_fap("2.1 x fast 2\n").unwrap_err();
    assert!(matches!(e, FapFileError::Header { line: 1, .. }), "{e}");
    assert_eq!(parse_fap("# nothing\n").unwrap_err(), FapFileError::Empty);
    let e = parse_fap(&format!("2.1 x 25 2\n{m}\n0 nan 2\n")).unwrap_err();
    assert!(
        matches!(
            e,
            FapFileError::Number {
                line: 3,
                column: 3,
                ..
            }
        ),
        "{e}"
    );
    let m1 = mask(&[1]);
    let e = parse_fap(&format!("{m1}\n0 20 1 1 0\n")).unwrap_err();
    assert!(e.to_string().contains("viseme"), "{e}");
}

#[test]
fn header_frame_count_mismatch_is_a_warning() {
    let text = format!("2.1 x 25 5\n{}\n0 1\n", mask(&[3]));
    let f = parse_fap(&text).unwrap();
    assert_eq!(f.warnings.len(), 1);
    assert!(f.warnings[0].message.contains("5 frames"));
}

#[test]
fn writing_then_reading_gives_the_same_frames() {
    let m = mask(&[1, 2, 3, 19, 48, 68]);
    let text = format!(
        "2.1 my clip 30 2\n{m}\n0 1 2 63 0 3 10 0 0 0 0 100 -5 70000 9\n{m}\n4 1 2 0 0 3 20 4 9 1 0 0.5 -5 -70000 9\n"
    );
    let f = parse_fap(&text).unwrap();
    let written = write_fap(&f);
    let back = parse_fap(&written).unwrap();
    assert_eq!(back.frames, f.frames);
    assert_eq!(
        (back.fps, back.name.clone()),
        (30.0, Some("my clip".to_string()))
    );
    assert_eq!(write_fap(&back), written);
}

#[test]
fn hostile_inputs_never_panic() {
    let m = mask(&[1, 2]);
    let cases = [
        String::new(),
        "\u{feff}".into(),
        "2.1".into(),
        "2.1 a b c d e f".into(),
        "inf x 25 1".into(),
        format!("2.1 x 25 1\n{m}\n0 1 2 3 4 5 6 7 8 9 10\n"),
        format!("2.1 x 25 1\n{m}\n0 999 1\n"),
        format!("2.1 x 25 1\n{m}\n-1 1 1\n"),
        format!("2.1 x 25 1\n{m}\n1e300 1 1\n"),
        format!("2.1 x 0.001 1\n{m}\n0.5 1 1\n0.7 1 1\n"),
        format!("{m} 1\n0 1 1 1\n"),
        "2.1 x 25 99999999999\n".into(),
    ];
    for c in &cases {
        let _ = parse_fap(c);
    }
}

#[test]
fn semaine_chunk_takes_its_frame_times_from_the_millisecond_stamps() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/semaine_chunk.fap"
    ))
    .unwrap();
    let f = parse_fap(&text).unwrap();
    assert_eq!((f.chunk, f.version.clone(), f.fps), (Some(17), None, 25.0));
    assert_eq!(f.timing, Timing::Milliseconds);
    let numbers: Vec<u32> = f.frames.iter().map(|f| f.number).collect();
    assert_eq!(numbers, [0, 1, 2, 3, 4], "2080 … 2240 ms, 40 ms apart");
    let times: Vec<f32> = numbers.iter().map(|n| *n as f32 / f.fps).collect();
    assert_eq!(times, [0.0, 0.04, 0.08, 0.12, 0.16]);
    assert_eq!(f.frames[2].fap.get(3), 360.0);
    assert_eq!(f.frames[3].fap.get(19), 1080.0);
    assert_eq!(f.frames[2].fap.get(48), -1000.0);
    assert_eq!(f.frames[0].fap.values.len(), 10);
    assert!(f.warnings.is_empty());
}

#[test]
fn semaine_chunk_with_uneven_or_single_stamps_stays_in_milliseconds() {
    let m = mask(&[3]);
    let f = parse_fap(&format!("4\n{m}\n500 10\n{m}\n620 20\n")).unwrap();
    assert_eq!(f.timing, Timing::Milliseconds);
    assert_eq!(f.frames[1].number, 3, "120 ms later is frame 3 at 25 fps");
    let one = parse_fap(&format!("4\r\n{m}\r\n1000\t7\r\n")).unwrap();
    assert_eq!((one.frames.len(), one.frames[0].fap.get(3)), (1, 7.0));
}

#[test]
fn damaged_semaine_chunks_name_the_line() {
    let m = mask(&[3, 4]);
    let e = parse_fap(&format!("17\n{m}\n0 1 2\n{m}\n40 1\n")).unwrap_err();
    assert!(
        matches!(
            e,
            FapFileError::ValueCount {
                line: 5,
                frame: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = parse_fap(&format!("17\n{m}\n0 1 2\n{m}\n10 1 2\n")).unwrap_err();
    assert!(
        matches!(
            e,
            FapFileError::Order {
                line: 5,
                frame: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = parse_fap("17\n0 1 2\n").unwrap_err();
    assert!(matches!(e, FapFileError::NoMask { line: 2, .. }), "{e}");
    let e = parse_fap(&format!("17\n{m}\nsoon 1 2\n")).unwrap_err();
    assert!(matches!(e, FapFileError::Number { line: 3, .. }), "{e}");
    assert!(matches!(parse_fap("17\n"), Err(FapFileError::Empty)));
    let e = parse_fap("seventeen\n").unwrap_err();
    assert!(matches!(e, FapFileError::Header { line: 1, .. }), "{e}");
    for hostile in ["-9\n", "99999999999999999999\n", "17\n17\n"] {
        let _ = parse_fap(hostile);
    }
}
