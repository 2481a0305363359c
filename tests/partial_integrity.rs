//! Integrity of partial results and of dump identities (issue 28), on a real LAMMPS run
//! (data_small): every case a hostile review found, as a regression test.
//! - a partial is sealed (a whole-file checksum in its HDF5 user block) and a damaged
//!   byte anywhere is refused before libhdf5 parses it;
//! - a partial whose arrays are inconsistent (re-sealed, so only the validation can
//!   catch them) is refused, naming the file and the dataset;
//! - a dump's identity is the hash of every byte: an edit in the middle that keeps the
//!   size, both ends and the modification time is seen by the cache, and a partial of
//!   other dumps, or one that knows only size and ends, never licenses a prune;
//! - the smaller cases: a run deeper than PATH_MAX, a foreign `.staging/`, `fit` and
//!   `figures` on an output directory whose commit was cut short.

mod common;

use common::{copy_run, data_small};
use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::output::partial;
use shearperc::output::seal;
use shearperc::simulation::prune::{prune_run, read_candidates};
use std::path::{Path, PathBuf};

use common::data_small_options as options;

fn partial_of(run: &Path, dest: &Path) {
    let o = AnalyzeOptions {
        partial: Some(dest.to_path_buf()),
        ..options(vec![run.to_path_buf()], Path::new("unused"))
    };
    analyze(&o, &Quiet).unwrap();
}

/// A partial of data_small's N = 256, rate 1e-4 run (30 frames, with its first frame
/// and g(r) pair counts), in `dir`.
fn made_partial(dir: &Path) -> PathBuf {
    let run = dir.join("run");
    copy_run(&data_small("N256_rate1e-4"), &run);
    let p = dir.join("p.partial.h5");
    partial_of(&run, &p);
    p
}

/// Replace dataset `name` of the partial at `path` with `data` (shape `shape`), then
/// re-seal it: a file whose checksum is right and whose content is not.
fn replace_dataset<T: hdf5::H5Type + Copy>(path: &Path, name: &str, data: &[T], shape: &[usize]) {
    {
        let f = hdf5::File::open_rw(path).unwrap();
        f.unlink(name).unwrap();
        let arr = ndarray::ArrayD::from_shape_vec(shape.to_vec(), data.to_vec()).unwrap();
        f.new_dataset_builder()
            .with_data(&arr)
            .create(name)
            .unwrap();
        f.close().unwrap();
    }
    seal::seal(path).unwrap();
}

fn read_dataset<T: hdf5::H5Type>(path: &Path, name: &str) -> (Vec<T>, Vec<usize>) {
    let f = hdf5::File::open(path).unwrap();
    let ds = f.dataset(name).unwrap();
    (ds.read_raw::<T>().unwrap(), ds.shape())
}

fn refused(path: &Path, expect: &str) {
    let err = partial::read(path).expect_err("a damaged partial must be refused");
    let text = err.to_string();
    assert!(
        text.contains(&path.display().to_string()),
        "names the file: {text}"
    );
    assert!(text.contains(expect), "expected {expect:?} in: {text}");
}

#[test]
fn a_partial_is_sealed_and_every_damaged_byte_is_refused_before_hdf5_reads_it() {
    let tmp = tempfile::tempdir().unwrap();
    let p = made_partial(tmp.path());
    let p_read = partial::read(&p).unwrap();
    assert!(matches!(p_read.seal, seal::Seal::Verified { .. }));
    assert!(p_read.identity.has_content_hashes());
    // the kept fraction at f* (the rank unit's q*) is recorded per frame, NaN exactly
    // where the frame never spans; a committed partial from before it has none
    let kept = p_read.result.data.first_spanning_kept.as_ref().unwrap();
    assert_eq!(kept.len(), 30);
    for (q, f) in kept.iter().zip(&p_read.result.data.first_spanning_force) {
        assert_eq!(q.is_some(), f.is_some());
        assert!(q.is_none_or(|q| q > 0.0 && q <= 1.0));
    }
    let old = partial::read(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("results/rate-law/N2048/rate1e-5/r00/analysis.partial.h5"),
    )
    .unwrap();
    assert_eq!(old.seal, seal::Seal::Unsealed);
    assert!(old.result.data.first_spanning_kept.is_none());
    assert!(!old.identity.has_content_hashes());
    let good = std::fs::read(&p).unwrap();
    let bad = tmp.path().join("bad.partial.h5");
    // 400 single-byte flips spread over the whole file, the seal's block included
    for k in 0..400 {
        let at = k * (good.len() - 1) / 399;
        let mut bytes = good.clone();
        bytes[at] ^= 1 << (k % 8);
        std::fs::write(&bad, &bytes).unwrap();
        let err = partial::read(&bad).expect_err("flipped byte accepted");
        assert!(err.to_string().contains("bad.partial.h5"), "{err}");
    }
    // cut short and grown
    for len in [0, 100, 511, 512, good.len() / 2, good.len() - 1] {
        std::fs::write(&bad, &good[..len]).unwrap();
        assert!(partial::read(&bad).is_err(), "truncated to {len} accepted");
    }
    let mut longer = good.clone();
    longer.extend_from_slice(b"appended");
    std::fs::write(&bad, &longer).unwrap();
    refused(&bad, "bytes after the seal");
    // still an HDF5 file for every other tool (h5py finds the superblock after the block)
    assert!(hdf5::File::open(&p).is_ok());
}

#[test]
fn inconsistent_arrays_are_refused_naming_file_and_dataset() {
    let tmp = tempfile::tempdir().unwrap();
    let good = made_partial(tmp.path());
    let case = |name: &str| {
        let p = tmp.path().join(format!("{name}.partial.h5"));
        std::fs::copy(&good, &p).unwrap();
        p
    };
    let (fsf, _) = read_dataset::<f64>(&good, "first_spanning_force");
    let (steps, _) = read_dataset::<i64>(&good, "timesteps");
    let (mean, _) = read_dataset::<f64>(&good, "mean_force");
    let (largest, lshape) = read_dataset::<u32>(&good, "frames/largest");
    let (chi, cshape) = read_dataset::<f64>(&good, "frames/chi_sum");
    let (edges, _) = read_dataset::<f64>(&good, "pair_counts/r_edges");
    let (connected, kshape) = read_dataset::<f64>(&good, "pair_counts/connected");
    let (thresholds, _) = read_dataset::<f64>(&good, "thresholds");
    let (nodes, nshape) = read_dataset::<u32>(&good, "first_frame/contact_nodes");
    let f = steps.len();
    assert_eq!(f, 30);

    let p = case("half_fsf");
    replace_dataset(&p, "first_spanning_force", &fsf[..f / 2], &[f / 2]);
    refused(
        &p,
        "dataset `first_spanning_force` has shape [15], expected [30]",
    );

    let p = case("short_mean");
    replace_dataset(&p, "mean_force", &mean[..10], &[10]);
    refused(&p, "dataset `mean_force` has shape [10]");

    let mut rev = steps.clone();
    rev.reverse();
    let p = case("reversed_steps");
    replace_dataset(&p, "timesteps", &rev, &[f]);
    refused(&p, "expected strictly increasing timesteps");
    let p = case("constant_steps");
    replace_dataset(&p, "timesteps", &vec![steps[0]; f], &[f]);
    refused(&p, "expected strictly increasing timesteps");
    let p = case("short_steps");
    replace_dataset(&p, "timesteps", &steps[..f - 1], &[f - 1]);
    refused(&p, "(one per frame (the length of `timesteps`))");

    for bad in [f64::INFINITY, f64::NEG_INFINITY, -0.01] {
        let mut v = fsf.clone();
        v[3] = bad;
        let p = case("bad_fsf");
        replace_dataset(&p, "first_spanning_force", &v, &[f]);
        refused(&p, "dataset `first_spanning_force`: value");
    }

    let mut v = largest.clone();
    v[0] = 1_950_000;
    let p = case("largest_over_n");
    replace_dataset(&p, "frames/largest", &v, &lshape);
    refused(
        &p,
        "dataset `frames/largest`: value 1950000 at index 0; expected a cluster size <= N = 256",
    );

    let mut v = chi.clone();
    v[5] = f64::NAN;
    let p = case("nan_chi");
    replace_dataset(&p, "frames/chi_sum", &v, &cshape);
    refused(&p, "dataset `frames/chi_sum`: value NaN");

    let p = case("edges");
    replace_dataset(
        &p,
        "pair_counts/r_edges",
        &edges[..edges.len() - 1],
        &[edges.len() - 1],
    );
    refused(&p, "dataset `pair_counts/pairs` has shape");

    let p = case("narrow_connected");
    let cols = kshape[1] - 1;
    let narrow: Vec<f64> = (0..kshape[0] * cols)
        .map(|i| connected[i / cols * kshape[1] + i % cols])
        .collect();
    replace_dataset(&p, "pair_counts/connected", &narrow, &[kshape[0], cols]);
    refused(&p, "dataset `pair_counts/connected` has shape");

    let mut rev = thresholds.clone();
    rev.reverse();
    let p = case("reversed_grid");
    replace_dataset(&p, "thresholds", &rev, &[rev.len()]);
    refused(
        &p,
        "dataset `thresholds` differs from the options' threshold grid",
    );

    let mut v = nodes.clone();
    v[1] = 256;
    let p = case("contact_out_of_range");
    replace_dataset(&p, "first_frame/contact_nodes", &v, &nshape);
    refused(&p, "dataset `first_frame/contact_nodes`: value 256");

    let p = case("no_positions");
    replace_dataset::<f64>(&p, "first_frame/positions", &[], &[0, 2]);
    refused(
        &p,
        "dataset `first_frame/positions` has shape [0, 2], expected [256, 2]",
    );

    for n in [0u64, 1 << 63] {
        let p = case("n_particles");
        {
            let file = hdf5::File::open_rw(&p).unwrap();
            file.delete_attr("n_particles").unwrap();
            file.new_attr::<u64>()
                .create("n_particles")
                .unwrap()
                .write_scalar(&n)
                .unwrap();
            file.close().unwrap();
        }
        seal::seal(&p).unwrap();
        refused(&p, &format!("attribute `n_particles` = {n}"));
    }

    // a dataset that claims far more than the file holds (a chunked, never written
    // dataset of 10^12 values): refused before anything is allocated for it
    let p = case("huge");
    {
        let file = hdf5::File::open_rw(&p).unwrap();
        file.unlink("mean_force").unwrap();
        file.new_dataset::<f64>()
            .chunk(1024)
            .shape(1_000_000_000_000usize)
            .create("mean_force")
            .unwrap();
        file.close().unwrap();
    }
    seal::seal(&p).unwrap();
    refused(
        &p,
        "dataset `mean_force` has shape [1000000000000], expected [30]",
    );
}

/// Set a file's modification time back to `t`.
fn set_mtime(path: &Path, t: std::time::SystemTime) {
    std::fs::File::options()
        .write(true)
        .open(path)
        .unwrap()
        .set_modified(t)
        .unwrap();
}

/// A plain-text copy of data_small's run (dumps only, judged by their frames), with the
/// force column of one middle frame's pairs rewritten digit for digit: the same size,
/// the same first and last 64 KiB, and (set back) the same modification time.
fn edit_middle_forces(pairs: &Path) {
    let text = std::fs::read_to_string(pairs).unwrap();
    let before = std::fs::metadata(pairs).unwrap().modified().unwrap();
    let frames: Vec<usize> = text
        .match_indices("ITEM: TIMESTEP")
        .map(|(i, _)| i)
        .collect();
    let start = frames[frames.len() / 2];
    let end = frames[frames.len() / 2 + 1];
    assert!(
        start > 1 << 16 && text.len() - end > 1 << 16,
        "the edit lies between both 64 KiB ends"
    );
    let out = format!(
        "{}{}{}",
        &text[..start],
        forces_to_nines(&text[start..end]),
        &text[end..]
    );
    assert_eq!(out.len(), text.len());
    assert_ne!(out, text);
    std::fs::write(pairs, out).unwrap();
    set_mtime(pairs, before);
}

/// A pairs frame with the force column's digits 1-8 turned into 9 (the same length;
/// rows are `id1 id2 dist force fx fy `, LAMMPS ends each with a space).
fn forces_to_nines(frame: &str) -> String {
    let mut out = String::with_capacity(frame.len());
    for line in frame.split_inclusive('\n') {
        if !line.as_bytes()[0].is_ascii_digit() || line.split_whitespace().count() != 6 {
            out.push_str(line);
            continue;
        }
        let mut field = 0;
        let mut in_token = false;
        for c in line.chars() {
            if c.is_whitespace() {
                in_token = false;
            } else if !in_token {
                in_token = true;
                field += 1;
            }
            out.push(if field == 4 && in_token && ('1'..='8').contains(&c) {
                '9'
            } else {
                c
            });
        }
    }
    out
}

/// The gzip members of a multi-member file (our decks gzip each frame on its own):
/// (start, end, decompressed text) each.
fn gzip_members(bytes: &[u8]) -> Vec<(usize, usize, String)> {
    use std::io::Read;
    let mut members = Vec::new();
    let mut pos = 0;
    while pos < bytes.len() {
        let mut d = flate2::bufread::GzDecoder::new(&bytes[pos..]);
        let mut text = String::new();
        d.read_to_string(&mut text).unwrap();
        let end = bytes.len() - d.into_inner().len();
        members.push((pos, end, text));
        pos = end;
    }
    members
}

/// Replace a middle frame of a gzipped pairs dump by the same frame with other forces,
/// recompressed and padded (a gzip header comment) to the old member's size: a valid
/// dump with the same frames, the same size and the same first and last 64 KiB.
fn swap_middle_frame_gz(pairs: &Path) {
    use std::io::Write;
    let bytes = std::fs::read(pairs).unwrap();
    let before = std::fs::metadata(pairs).unwrap().modified().unwrap();
    let members = gzip_members(&bytes);
    let (start, end, text) = members
        .iter()
        .find(|(s, e, _)| *s > 1 << 16 && bytes.len() - e > 1 << 16)
        .expect("a frame between both 64 KiB ends")
        .clone();
    let edited = forces_to_nines(&text);
    let compress = |comment: Option<Vec<u8>>| {
        let mut b = flate2::GzBuilder::new();
        if let Some(c) = comment {
            b = b.comment(c);
        }
        let mut e = b.write(Vec::new(), flate2::Compression::best());
        e.write_all(edited.as_bytes()).unwrap();
        e.finish().unwrap()
    };
    let bare = compress(None).len();
    let target = end - start;
    assert!(
        bare < target,
        "the edited frame compresses to {bare} >= {target} bytes"
    );
    let member = compress(Some(vec![b'x'; target - bare - 1]));
    assert_eq!(member.len(), target);
    let mut out = bytes[..start].to_vec();
    out.extend_from_slice(&member);
    out.extend_from_slice(&bytes[end..]);
    assert_eq!(out.len(), bytes.len());
    std::fs::write(pairs, out).unwrap();
    set_mtime(pairs, before);
}

fn gunzip(from: &Path, to: &Path) {
    use std::io::Read;
    let mut text = Vec::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(from).unwrap())
        .read_to_end(&mut text)
        .unwrap();
    std::fs::write(to, text).unwrap();
}

#[test]
fn an_edit_in_the_middle_of_a_dump_is_seen_by_the_cache() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("runs/plain");
    std::fs::create_dir_all(&run).unwrap();
    let src = data_small("N256_rate1e-4");
    gunzip(&src.join("atoms.dump.gz"), &run.join("atoms.dump"));
    gunzip(&src.join("pairs.dump.gz"), &run.join("pairs.dump"));
    // the column roles only (no file names, no DONE: the dumps are judged by their frames)
    std::fs::write(
        run.join("run.json"),
        r#"{"columns": {"pairs": {"id1": "c_prl[1]", "id2": "c_prl[2]", "force": "c_pl[2]"}}}"#,
    )
    .unwrap();
    let out = tmp.path().join("out");
    let cached = AnalyzeOptions {
        cache: true,
        ..options(vec![run.clone()], &out)
    };
    analyze(&cached, &Quiet).unwrap();
    let first = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    edit_middle_forces(&run.join("pairs.dump"));
    analyze(&cached, &Quiet).unwrap();
    let second = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    let fresh = tmp.path().join("fresh");
    analyze(&options(vec![run.clone()], &fresh), &Quiet).unwrap();
    let expected = std::fs::read_to_string(fresh.join("curves.csv")).unwrap();
    assert_ne!(first, expected, "the edit changes the curves");
    assert_eq!(
        second, expected,
        "the cache must not stand for the edited dumps"
    );
}

#[test]
fn prune_refuses_partials_of_other_dumps_and_partials_without_content_hashes() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    copy_run(&data_small("N256_rate1e-4"), &run);
    let results = tmp.path().join("results");
    let p = results.join("run.partial.h5");
    partial_of(&run, &p);
    // the dumps are replaced by others of the same size and frames whose middle differs
    // (one frame's forces), both 64 KiB ends and the mtime kept: a valid DONE run
    let pairs = run.join("pairs.dump.gz");
    let original = std::fs::read(&pairs).unwrap();
    swap_middle_frame_gz(&pairs);
    let candidates = read_candidates(std::slice::from_ref(&results)).unwrap();
    let err = prune_run(&run, &candidates, false).unwrap_err().to_string();
    assert!(
        err.contains("no partial result stands for its dumps"),
        "{err}"
    );
    assert!(err.contains("content hashes differ"), "{err}");
    assert!(
        err.contains("though their sizes and both ends agree"),
        "{err}"
    );
    assert!(
        pairs.exists() && run.join("atoms.dump.gz").exists(),
        "nothing deleted"
    );

    // the original dumps back, and the partial stripped of its content hashes (as a
    // partial written before them): it merges, but it licenses no prune
    std::fs::write(&pairs, &original).unwrap();
    {
        let file = hdf5::File::open_rw(&p).unwrap();
        let text = file
            .attr("identity")
            .unwrap()
            .read_scalar::<hdf5::types::VarLenUnicode>()
            .unwrap()
            .as_str()
            .to_string();
        let mut identity: serde_json::Value = serde_json::from_str(&text).unwrap();
        for file in ["atoms", "pairs"] {
            identity[file].as_object_mut().unwrap().remove("content");
        }
        file.delete_attr("identity").unwrap();
        let v: hdf5::types::VarLenUnicode = identity.to_string().parse().unwrap();
        file.new_attr::<hdf5::types::VarLenUnicode>()
            .create("identity")
            .unwrap()
            .write_scalar(&v)
            .unwrap();
        file.close().unwrap();
    }
    seal::seal(&p).unwrap();
    let legacy = partial::read(&p).unwrap();
    assert!(!legacy.identity.has_content_hashes());
    let merged = tmp.path().join("merged");
    analyze(&options(vec![p.clone()], &merged), &Quiet).unwrap();
    let candidates = read_candidates(std::slice::from_ref(&results)).unwrap();
    let err = prune_run(&run, &candidates, false).unwrap_err().to_string();
    assert!(err.contains("cannot license deleting dumps"), "{err}");
    assert!(pairs.exists());
    // a partial of exactly these dumps, with content hashes, does
    partial_of(&run, &p);
    let candidates = read_candidates(std::slice::from_ref(&results)).unwrap();
    prune_run(&run, &candidates, false).unwrap();
    assert!(!pairs.exists());
}

#[test]
fn a_run_deeper_than_path_max_is_an_error_not_a_silent_skip() {
    use std::ffi::CString;
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("deep");
    std::fs::create_dir(&root).unwrap();
    // directories made relative to an open descriptor, so that their full path can
    // exceed PATH_MAX (4096) while each call stays short
    let name = CString::new("d".repeat(200)).unwrap();
    let mut fd = unsafe {
        libc::open(
            CString::new(root.as_os_str().to_str().unwrap())
                .unwrap()
                .as_ptr(),
            libc::O_DIRECTORY,
        )
    };
    assert!(fd >= 0);
    for _ in 0..25 {
        assert_eq!(unsafe { libc::mkdirat(fd, name.as_ptr(), 0o755) }, 0);
        let next = unsafe { libc::openat(fd, name.as_ptr(), libc::O_DIRECTORY) };
        assert!(next >= 0);
        unsafe { libc::close(fd) };
        fd = next;
    }
    for dump in ["atoms.dump", "pairs.dump"] {
        let f = CString::new(dump).unwrap();
        let w = unsafe { libc::openat(fd, f.as_ptr(), libc::O_CREAT | libc::O_WRONLY, 0o644) };
        assert!(w >= 0);
        unsafe { libc::close(w) };
    }
    unsafe { libc::close(fd) };
    let err = analyze(
        &options(vec![root.clone()], &tmp.path().join("out")),
        &Quiet,
    )
    .expect_err("a run that cannot be reached must not vanish in silence");
    let text = err.to_string();
    assert!(text.contains("dddd"), "names the path: {text}");
}

#[test]
fn a_foreign_staging_directory_is_kept_and_an_interrupted_commit_stops_fit_and_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let runs = tmp.path().join("runs");
    copy_run(&data_small("N256_rate1e-4"), &runs.join("N256_rate1e-4"));
    // someone's own directory named .staging: refused and left as it was
    let out = tmp.path().join("out");
    std::fs::create_dir_all(out.join(".staging")).unwrap();
    std::fs::write(out.join(".staging/notes.txt"), "mine").unwrap();
    let err = analyze(&options(vec![runs.clone()], &out), &Quiet)
        .unwrap_err()
        .to_string();
    assert!(err.contains("was not made by shearperc"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join(".staging/notes.txt")).unwrap(),
        "mine"
    );

    // a finished analysis, then as if killed during its next commit: summary.json gone,
    // the marked staging directory left
    let done = tmp.path().join("done");
    analyze(&options(vec![runs.clone()], &done), &Quiet).unwrap();
    std::fs::remove_file(done.join("summary.json")).unwrap();
    std::fs::create_dir_all(done.join(".staging")).unwrap();
    std::fs::write(
        done.join(".staging")
            .join(shearperc::output::commit::STAGING_MARKER),
        "staged",
    )
    .unwrap();
    for args in [
        vec![
            "figures".to_string(),
            done.join("results.h5").to_str().unwrap().to_string(),
        ],
        vec!["fit".to_string(), done.to_str().unwrap().to_string()],
    ] {
        let o = common::shearperc().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} ran on a mixed directory");
        assert!(
            stderr.contains("an analysis was stopped while it moved its outputs in"),
            "{args:?}: {stderr}"
        );
    }
}
