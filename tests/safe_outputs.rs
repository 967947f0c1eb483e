//! Safe outputs (issue 7, item 3): every whole output file is written atomically
//! through `rocksph::output::write_atomic_with`. Tests run as root in CI, where
//! permission bits do not stop a write, so the failures here are injected in
//! ways that hold for root too: an error returned part-way by the writer
//! (ENOSPC), a path whose parent is a regular file (ENOTDIR), and on Linux the
//! temporary file pointed at `/dev/full`, whose writes fail with ENOSPC.

use rocksph::case::Case;
use rocksph::driver::checkpoint;
use rocksph::output::{tmp_path, write_atomic, write_atomic_with};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// A fresh, empty folder under Cargo's per-test scratch space.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("safe_outputs")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch folder");
    dir
}

/// The names in a folder, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("list folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

const ENOSPC: i32 = 28;

/// A writer that passes `left` bytes on, then fails with ENOSPC (a full disk
/// part-way through a file).
struct FullAfter<'a> {
    inner: &'a mut dyn Write,
    left: usize,
}

impl Write for FullAfter<'_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.left == 0 {
            return Err(io::Error::from_raw_os_error(ENOSPC));
        }
        let n = buf.len().min(self.left);
        self.left -= n;
        self.inner.write(&buf[..n])
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

/// A successful write replaces the file and leaves no temporary file.
#[test]
fn atomic_write_replaces_and_leaves_no_tmp() {
    let dir = scratch("replace");
    let p = dir.join("summary.json");
    write_atomic(&p, b"first").expect("first write");
    write_atomic(&p, b"second, longer").expect("second write");
    assert_eq!(std::fs::read(&p).unwrap(), b"second, longer");
    assert_eq!(listing(&dir), vec!["summary.json"]);
}

/// ENOSPC part-way through: a one-line message naming the file, the OS reason
/// and the disk-full hint; the old file byte-identical; no temporary file left.
#[test]
fn disk_full_mid_write_keeps_the_old_file() {
    let dir = scratch("enospc");
    let p = dir.join("snapshot_00000010.vtu");
    let old: Vec<u8> = (0..5000u32).flat_map(|i| i.to_le_bytes()).collect();
    write_atomic(&p, &old).expect("first write");
    let new = vec![7u8; 100_000];
    let e = write_atomic_with(&p, |w| {
        FullAfter {
            inner: w,
            left: 30_000,
        }
        .write_all(&new)
    })
    .expect_err("the injected ENOSPC must fail the write");
    let msg = e.to_string();
    assert_eq!(e.raw_os_error(), Some(ENOSPC), "{msg}");
    assert!(!msg.contains('\n'), "one line: {msg}");
    assert!(
        msg.contains(&p.display().to_string()),
        "names the file: {msg}"
    );
    let os_reason = io::Error::from_raw_os_error(ENOSPC).to_string();
    assert!(msg.contains(&os_reason), "gives the OS reason: {msg}");
    assert!(msg.contains("disk full: free space on"), "hint: {msg}");
    assert!(
        msg.contains(&format!("the previous {} is intact", p.display())),
        "says the old file is intact: {msg}"
    );
    assert_eq!(std::fs::read(&p).unwrap(), old, "old file byte-identical");
    assert!(!tmp_path(&p).exists(), "temporary file removed");
    assert_eq!(listing(&dir), vec!["snapshot_00000010.vtu"]);
}

/// A failure in the writer itself (not only the disk) also removes the
/// temporary file, and a file that did not exist is still absent.
#[test]
fn failed_first_write_leaves_nothing() {
    let dir = scratch("first-fails");
    let p = dir.join("failure_report.json");
    let e = write_atomic_with(&p, |w| {
        w.write_all(b"{\"partial\":")?;
        Err(io::Error::from_raw_os_error(ENOSPC))
    })
    .expect_err("must fail");
    assert!(
        e.to_string()
            .contains(&format!("{} was not written", p.display())),
        "{e}"
    );
    assert!(listing(&dir).is_empty(), "left: {:?}", listing(&dir));
}

/// A path whose parent is a regular file cannot be created (ENOTDIR, also for
/// root): the message names the file, the reason and what to do.
#[test]
fn parent_is_a_file_cannot_create() {
    let dir = scratch("enotdir");
    let blocker = dir.join("not-a-folder");
    std::fs::write(&blocker, b"x").unwrap();
    let p = blocker.join("summary.json");
    let e = write_atomic(&p, b"{}").expect_err("cannot create under a file");
    let msg = e.to_string();
    assert_eq!(e.kind(), io::ErrorKind::NotADirectory, "{msg}");
    assert!(msg.contains(&p.display().to_string()), "{msg}");
    assert!(msg.contains("creating the temporary file"), "{msg}");
    assert!(msg.contains("is a file, not a folder"), "{msg}");
    assert!(!msg.contains('\n'), "{msg}");
    assert_eq!(std::fs::read(&blocker).unwrap(), b"x");
}

fn small_case() -> Case {
    Case::from_json(
        r#"{
  "name": "safe-outputs",
  "dimension": "2d-plane-strain",
  "geometry": { "shape": "box", "size": [0.004, 0.006] },
  "particles": { "spacing": 5.0e-4 },
  "material": { "preset": "granite", "model": "elastic" },
  "loading": { "kind": "platens", "v0": 0.1 },
  "run": { "end_time": 1.0e-6 }
}"#,
        &[],
    )
    .expect("valid case")
}

fn header(case: &Case, step: u64, particles: usize) -> checkpoint::Header {
    checkpoint::Header {
        case: case.clone(),
        driver: checkpoint::DriverState {
            step,
            time: step as f64 * 1e-8,
            ..Default::default()
        },
        snapshots: Vec::new(),
        backend: "cpu".into(),
        particles,
    }
}

/// A checkpoint whose writing fails part-way leaves the previous checkpoint
/// byte-identical and readable by `checkpoint::read`, and no temporary file.
#[test]
fn failed_checkpoint_keeps_the_previous_one() {
    let dir = scratch("checkpoint");
    let case = small_case();
    let s0 = rocksph::setup::try_build(&case).expect("build");
    checkpoint::write(&dir, &header(&case, 10, s0.len()), &s0).expect("first checkpoint");
    let before = std::fs::read(checkpoint::path(&dir)).unwrap();

    let mut s1 = s0.clone();
    for v in &mut s1.v {
        v[1] = -0.25;
    }
    let h1 = header(&case, 20, s1.len());
    let e = write_atomic_with(&checkpoint::path(&dir), |w| {
        checkpoint::encode(
            &mut FullAfter {
                inner: w,
                left: 4096,
            },
            &h1,
            &s1,
        )
    })
    .expect_err("injected ENOSPC");
    let msg = e.to_string();
    assert!(msg.contains("disk full"), "{msg}");
    assert!(
        msg.contains(&format!(
            "the previous {} is intact",
            checkpoint::path(&dir).display()
        )),
        "{msg}"
    );
    assert_eq!(std::fs::read(checkpoint::path(&dir)).unwrap(), before);
    let (h, s) = checkpoint::read(&dir).expect("the previous checkpoint reads");
    assert_eq!(h.driver.step, 10);
    assert_eq!(s, s0);
    assert_eq!(listing(&dir), vec!["checkpoint.bin"]);

    // And a complete second checkpoint replaces it.
    checkpoint::write(&dir, &h1, &s1).expect("second checkpoint");
    let (h, s) = checkpoint::read(&dir).expect("the new checkpoint reads");
    assert_eq!((h.driver.step, s), (20, s1));
    assert_eq!(listing(&dir), vec!["checkpoint.bin"]);
}

/// The real `checkpoint::write`, with the disk really full: its temporary file
/// is a link to `/dev/full` (Linux; every write to it fails with ENOSPC, for
/// root too). The error names the checkpoint and says the previous one is
/// intact; `checkpoint::read` still returns it; the link is gone.
#[cfg(target_os = "linux")]
#[test]
fn checkpoint_write_on_a_full_disk() {
    if !Path::new("/dev/full").exists() {
        eprintln!("SKIPPED: no /dev/full");
        return;
    }
    let dir = scratch("dev-full");
    let case = small_case();
    let s0 = rocksph::setup::try_build(&case).expect("build");
    checkpoint::write(&dir, &header(&case, 10, s0.len()), &s0).expect("first checkpoint");
    let tmp = tmp_path(&checkpoint::path(&dir));
    std::os::unix::fs::symlink("/dev/full", &tmp).expect("link the tmp file to /dev/full");
    let e = checkpoint::write(&dir, &header(&case, 20, s0.len()), &s0)
        .expect_err("writing to /dev/full fails");
    let msg = format!("{e:#}");
    assert!(msg.contains("disk full: free space on"), "{msg}");
    assert!(msg.contains("checkpoint.bin is intact"), "{msg}");
    assert!(!msg.contains('\n'), "{msg}");
    let (h, _) = checkpoint::read(&dir).expect("previous checkpoint still reads");
    assert_eq!(h.driver.step, 10);
    assert!(tmp.symlink_metadata().is_err(), "temporary link removed");
    assert_eq!(listing(&dir), vec!["checkpoint.bin"]);
}

/// The history writer's errors name history.csv too (it is appended row by
/// row, not atomic; a failure there must still say which file).
#[test]
fn history_create_error_names_the_file() {
    let dir = scratch("history");
    let blocker = dir.join("file");
    std::fs::write(&blocker, b"x").unwrap();
    let p = blocker.join("history.csv");
    let e = match rocksph::output::HistoryWriter::create(&p) {
        Ok(_) => panic!("created a file under a regular file"),
        Err(e) => e,
    };
    assert!(e.to_string().contains(&p.display().to_string()), "{e}");
    assert!(e.to_string().contains("not a folder"), "{e}");
}
