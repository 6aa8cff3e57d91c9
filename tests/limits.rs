//! Limits: the memory guard of the readers refuses hostile headers and files above the
//! limit with one line, before allocating.

use holefill::io::{announced_counts, read_mesh, Format};
use holefill::limits::{check_counts, parse_size};
use holefill::Error;

fn temp_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("holefill-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn sizes_parse_with_units() {
    assert_eq!(parse_size("100").unwrap(), 100);
    assert_eq!(parse_size("4k").unwrap(), 4096);
    assert_eq!(parse_size("1.5G").unwrap(), 3 << 29);
    assert_eq!(parse_size("2TiB").unwrap(), 2 << 40);
    for bad in ["", "0", "-1G", "x", "4Q", "nan", "1e400"] {
        assert!(matches!(parse_size(bad), Err(Error::InvalidOption { name: "max_memory", .. })), "{bad}");
    }
}

#[test]
fn headers_announce_their_counts() {
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nelement face 7\nproperty list uchar int vertex_indices\nend_header\n";
    assert_eq!(announced_counts(ply, Format::Ply), (1_000_000_000_000, 7));
    assert_eq!(announced_counts(b"OFF\n# c\n12 20 0\n", Format::Off), (12, 20));
    assert_eq!(announced_counts(b"OFF 3 1 0\n", Format::Off), (3, 1));
    let mut stl = vec![b' '; 80];
    stl.extend_from_slice(&4_000_000_000u32.to_le_bytes());
    assert_eq!(announced_counts(&stl, Format::Stl), (12_000_000_000, 4_000_000_000));
    assert_eq!(announced_counts(b"v 0 0 0\nv 1 0 0\n v 0 1 0\nvt 0 0\nf 1 2 3\n", Format::Obj), (3, 1));
}

#[test]
fn a_header_claiming_a_trillion_vertices_fails_fast_with_one_line() {
    // the file cannot hold them: the reader refuses it as truncated, before allocating
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\0\0\0\0";
    let path = temp_file("trillion.ply", ply);
    let err = read_mesh(&path).unwrap_err();
    let message = err.to_string();
    assert!(matches!(err, Error::File { .. }), "{err:?}");
    assert!(message.contains("expected 1000000000000 vertices"), "{message}");
    assert!(!message.contains('\n'));
}

#[test]
fn a_file_above_the_limit_is_refused_and_one_below_is_read() {
    assert!(check_counts(10_000, 20_000, 1 << 20, 1 << 30).is_ok());
    let err = check_counts(10_000_000, 20_000_000, 1 << 20, 1 << 30).unwrap_err();
    assert!(matches!(err, Error::TooLarge(_)));
    assert!(err.to_string().contains("above the memory limit of 1.0 GiB"), "{err}");
}
