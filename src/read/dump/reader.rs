//! Streaming reader of multi-frame LAMMPS text dumps, plain or gzip (detected by its
//! magic bytes, concatenated gzip members included). It yields one [`RawFrame`] at a
//! time, so memory is bounded by the frames in flight, never by the file size.

use super::header;
use crate::cell::Cell;
use crate::error::{Error, Result};
use crate::frame::Truncation;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

/// The box of a frame as LAMMPS writes it.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxBounds {
    /// Tilted (triclinic) box.
    pub triclinic: bool,
    /// Bounding-box lower bounds (xlo_bound, ylo_bound, zlo_bound).
    pub lo_bound: [f64; 3],
    /// Bounding-box upper bounds.
    pub hi_bound: [f64; 3],
    /// Tilt factors xy, xz, yz (zero for orthogonal boxes).
    pub tilt: [f64; 3],
    /// Boundary flags per dimension, e.g. "pp".
    pub flags: [String; 3],
}

impl BoxBounds {
    /// The 2D periodic cell of this bounding box ([`Cell::from_lammps_bounds`]).
    pub fn cell(&self) -> Cell {
        Cell::from_lammps_bounds(
            [self.lo_bound[0], self.lo_bound[1]],
            [self.hi_bound[0], self.hi_bound[1]],
            self.tilt[0],
        )
    }
}

/// One frame's header and its unparsed rows.
#[derive(Clone, Debug)]
pub struct RawFrame {
    /// MD timestep.
    pub timestep: i64,
    /// Number of rows (atoms or local entries).
    pub rows: usize,
    /// The box.
    pub bounds: BoxBounds,
    /// Column names from the `ITEM: ATOMS` / `ITEM: ENTRIES` line.
    pub columns: Vec<String>,
    /// The rows, newline-terminated.
    pub body: Vec<u8>,
    /// 1-based line number of `ITEM: TIMESTEP`.
    pub first_line: u64,
    /// 1-based line number of the first row.
    pub body_line: u64,
}

/// Streaming reader of one dump file.
pub struct DumpReader {
    path: PathBuf,
    input: Box<dyn BufRead + Send>,
    line: u64,
    line_buf: String,
    truncation: Option<Truncation>,
    frames_read: u64,
    /// Most text bytes the file can hold (its size, or for gzip its size times deflate's
    /// largest ratio); None for other sources. Bounds the row counts a header may claim.
    text_bound: Option<u64>,
    /// The file's compression (read errors of a compressed one likely mean a corrupt
    /// stream).
    compression: DetectedCompression,
    /// The last frame's row count and the line that gave it: a frame header that is
    /// not where that count puts it most likely means the count is wrong.
    last_count: Option<(usize, u64)>,
}

/// How a dump file is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum DetectedCompression {
    None,
    Gzip,
    Zstd,
}

/// The zstd frame magic number, little-endian 0xFD2FB528.
const ZSTD_MAGIC: [u8; 4] = [0x28, 0xb5, 0x2f, 0xfd];

/// A bound on zstd's compression ratio: a block of up to 128 KiB can be a 4-byte RLE
/// block, so text is at most ~2^15 times the file; 2^16 leaves room for frame headers.
const ZSTD_MAX_RATIO: u64 = 1 << 16;

/// Largest pre-allocation of a frame's body (64 MiB); beyond it the body grows as rows
/// arrive, so a header count never sizes an allocation by itself.
const MAX_BODY_PREALLOCATION: usize = 1 << 26;

/// Deflate's largest compression ratio (about 1032:1), so a gzip file of `n` bytes
/// holds at most `n * 1032` bytes of text.
const DEFLATE_MAX_RATIO: u64 = 1032;

impl DumpReader {
    /// Open a dump: plain, gzip or zstd (told apart by their magic bytes, not the name;
    /// multi-member gzip and multi-frame zstd streams read as one text).
    pub fn open(path: &Path) -> Result<DumpReader> {
        let mut file = File::open(path).map_err(|e| Error::io(path, e))?;
        let mut magic = [0u8; 4];
        let n = read_prefix(&mut file, &mut magic).map_err(|e| Error::io(path, e))?;
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        let size = file.metadata().map_err(|e| Error::io(path, e))?.len();
        let compression = if n >= 2 && magic[..2] == [0x1f, 0x8b] {
            DetectedCompression::Gzip
        } else if n == 4 && magic == ZSTD_MAGIC {
            DetectedCompression::Zstd
        } else {
            DetectedCompression::None
        };
        let input: Box<dyn BufRead + Send> = match compression {
            DetectedCompression::Gzip => Box::new(BufReader::with_capacity(
                1 << 18,
                flate2::read::MultiGzDecoder::new(BufReader::with_capacity(1 << 16, file)),
            )),
            DetectedCompression::Zstd => Box::new(BufReader::with_capacity(
                1 << 18,
                zstd::stream::read::Decoder::new(file).map_err(|e| Error::io(path, e))?,
            )),
            DetectedCompression::None => Box::new(BufReader::with_capacity(1 << 18, file)),
        };
        let mut reader = DumpReader::from_reader(path, input);
        reader.compression = compression;
        reader.text_bound = Some(match compression {
            DetectedCompression::Gzip => size.saturating_mul(DEFLATE_MAX_RATIO),
            DetectedCompression::Zstd => size.saturating_mul(ZSTD_MAX_RATIO),
            DetectedCompression::None => size,
        });
        Ok(reader)
    }

    /// Read from any buffered source (tests, pipes); `path` names it in errors.
    pub fn from_reader(path: &Path, input: Box<dyn BufRead + Send>) -> DumpReader {
        DumpReader {
            path: path.to_path_buf(),
            input,
            line: 0,
            line_buf: String::new(),
            truncation: None,
            frames_read: 0,
            text_bound: None,
            compression: DetectedCompression::None,
            last_count: None,
        }
    }

    /// The file read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// If the last frame was cut short by the end of the file, what was dropped.
    pub fn truncation(&self) -> Option<&Truncation> {
        self.truncation.as_ref()
    }

    /// Complete frames read so far.
    pub fn frames_read(&self) -> u64 {
        self.frames_read
    }

    /// Next line (without its newline), or None at EOF. A final line without a
    /// newline is returned with `complete = false`.
    fn next_line(&mut self) -> Result<Option<bool>> {
        self.line_buf.clear();
        let n = self
            .input
            .read_line(&mut self.line_buf)
            .map_err(|e| self.io_error(e))?;
        if n == 0 {
            return Ok(None);
        }
        self.line += 1;
        let complete = self.line_buf.ends_with('\n');
        while self.line_buf.ends_with('\n') || self.line_buf.ends_with('\r') {
            self.line_buf.pop();
        }
        if self.line_buf.contains('\r') {
            return Err(Error::parse(
                &self.path,
                self.line,
                "a carriage return (CR) inside a line: the file's lines end in CR alone, \
                 expected LF or CR LF (convert it with `tr '\\r' '\\n'`)",
            ));
        }
        Ok(Some(complete))
    }

    fn io_error(&self, e: std::io::Error) -> Error {
        if self.compression == DetectedCompression::None
            && e.kind() == std::io::ErrorKind::InvalidData
        {
            return Error::parse(
                &self.path,
                self.line + 1,
                "not UTF-8 text: this is neither a LAMMPS text dump nor gzip or zstd (a binary or corrupt file?)",
            );
        }
        Error::input(
            &self.path,
            format!(
                "read failed at line {}: {e}{}",
                self.line + 1,
                self.read_hint()
            ),
        )
    }

    /// What a failed read most likely means.
    fn read_hint(&self) -> &'static str {
        match self.compression {
            DetectedCompression::Gzip => " (a corrupt or truncated gzip stream?)",
            DetectedCompression::Zstd => " (a corrupt or truncated zstd stream?)",
            DetectedCompression::None => "",
        }
    }

    /// Records that the frame beginning at `first_line` is incomplete (the file ends
    /// inside it): the reader then ends, and [`DumpReader::truncation`] says why.
    fn truncated(&mut self, first_line: u64, timestep: Option<i64>, message: String) {
        self.truncation = Some(Truncation {
            path: self.path.clone(),
            line: first_line,
            timestep,
            message,
        });
    }

    /// A header line that must be present; None means EOF inside the header.
    fn header_line(&mut self) -> Result<Option<()>> {
        match self.next_line()? {
            Some(true) => Ok(Some(())),
            _ => Ok(None),
        }
    }

    fn expect_item(&mut self, what: &str) -> Result<String> {
        match header::item(&self.line_buf) {
            Some(text) if text.starts_with(what) => Ok(text.to_string()),
            _ => Err(Error::parse(
                &self.path,
                self.line,
                format!("found '{}', expected 'ITEM: {what}'", self.line_buf),
            )),
        }
    }

    /// Read the next complete frame; Ok(None) at the end of the file (see
    /// [`DumpReader::truncation`] for a dropped partial frame).
    pub fn next_frame(&mut self) -> Result<Option<RawFrame>> {
        if !self.skip_blank_lines()? {
            return Ok(None);
        }
        let first_line = self.line;
        self.expect_frame_start()?;
        let Some(header) = self.frame_header(first_line)? else {
            return Ok(None);
        };
        let body_line = self.line + 1;
        let Some(body) = self.frame_rows(first_line, &header)? else {
            return Ok(None);
        };
        self.line += header.rows as u64;
        self.frames_read += 1;
        self.last_count = Some((header.rows, header.count_line));
        Ok(Some(RawFrame {
            timestep: header.timestep,
            rows: header.rows,
            bounds: header.bounds,
            columns: header.columns,
            body,
            first_line,
            body_line,
        }))
    }

    /// Moves to the next non-blank line; false at the end of the file (an error when the
    /// file holds nothing at all).
    fn skip_blank_lines(&mut self) -> Result<bool> {
        loop {
            match self.next_line()? {
                None => {
                    if self.frames_read == 0 && self.line == 0 {
                        return Err(Error::input(
                            &self.path,
                            "empty file, expected a LAMMPS dump starting with 'ITEM: TIMESTEP'",
                        ));
                    }
                    return Ok(false);
                }
                Some(_) if self.line_buf.trim().is_empty() => continue,
                Some(_) => return Ok(true),
            }
        }
    }

    /// The line must open a frame (`ITEM: TIMESTEP`); when it does not and a frame came
    /// before, the error says how many rows that frame's count announced, the likely
    /// culprit.
    fn expect_frame_start(&mut self) -> Result<()> {
        match (self.last_count, self.expect_item("TIMESTEP")) {
            (_, Ok(_)) => Ok(()),
            (
                Some((rows, count_line)),
                Err(Error::Parse {
                    path,
                    line,
                    message,
                }),
            ) => Err(Error::parse(
                path,
                line,
                format!(
                    "{message}, after the {rows} rows that line {count_line} announced \
                     (is that count wrong?)"
                ),
            )),
            (_, Err(e)) => Err(e),
        }
    }

    /// Reads the next header line; false (the truncation recorded) when the file ends
    /// there, inside the header of the frame that began at `first_line`, before `what`.
    fn header_line_before(
        &mut self,
        first_line: u64,
        timestep: Option<i64>,
        what: &str,
    ) -> Result<bool> {
        if self.header_line()?.is_some() {
            return Ok(true);
        }
        self.truncated(
            first_line,
            timestep,
            format!("the file ends inside the frame header, before {what}"),
        );
        Ok(false)
    }

    /// The header after `ITEM: TIMESTEP`: timestep, row count, box and column names
    /// (None: the file ends inside it).
    fn frame_header(&mut self, first_line: u64) -> Result<Option<FrameHeader>> {
        if !self.header_line_before(first_line, None, "the timestep")? {
            return Ok(None);
        }
        let timestep = header::integer_line(&self.line_buf).ok_or_else(|| {
            self.parse_error(format!(
                "found '{}', expected an integer timestep",
                self.line_buf
            ))
        })?;
        let ts = Some(timestep);
        if !self.header_line_before(first_line, ts, "'ITEM: NUMBER OF ...'")? {
            return Ok(None);
        }
        self.expect_item("NUMBER OF")?;
        if !self.header_line_before(first_line, ts, "the number of rows")? {
            return Ok(None);
        }
        let count_line = self.line;
        let rows = header::integer_line(&self.line_buf)
            .filter(|&v| v >= 0)
            .ok_or_else(|| {
                self.parse_error(format!(
                    "found '{}', expected a non-negative row count",
                    self.line_buf
                ))
            })? as usize;
        let Some(bounds) = self.box_bounds(first_line, ts)? else {
            return Ok(None);
        };
        let Some(columns) = self.column_names(first_line, ts)? else {
            return Ok(None);
        };
        self.check_rows_fit(rows, columns.len(), count_line)?;
        Ok(Some(FrameHeader {
            timestep,
            rows,
            count_line,
            bounds,
            columns,
        }))
    }

    /// A parse error at the current line.
    fn parse_error(&self, message: impl Into<String>) -> Error {
        Error::parse(&self.path, self.line, message)
    }

    /// `ITEM: BOX BOUNDS ...` and its three lines (None: the file ends inside them).
    fn box_bounds(&mut self, first_line: u64, ts: Option<i64>) -> Result<Option<BoxBounds>> {
        if !self.header_line_before(first_line, ts, "'ITEM: BOX BOUNDS'")? {
            return Ok(None);
        }
        let box_text = self.expect_item("BOX BOUNDS")?;
        let (triclinic, flags) = header::box_item(&box_text).ok_or_else(|| {
            self.parse_error(format!(
                "found 'ITEM: {box_text}', expected 'ITEM: BOX BOUNDS [xy xz yz] xx yy zz'"
            ))
        })?;
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        let mut tilt = [0.0; 3];
        for d in 0..3 {
            if !self.header_line_before(first_line, ts, "the box bounds")? {
                return Ok(None);
            }
            let (l, h, t) = header::bounds_line(&self.line_buf).ok_or_else(|| {
                self.parse_error(format!(
                    "found '{}', expected box bounds 'lo hi{}'",
                    self.line_buf,
                    if triclinic { " tilt" } else { "" }
                ))
            })?;
            if !(l.is_finite() && h.is_finite() && t.is_none_or(f64::is_finite)) || h <= l {
                return Err(self.parse_error(format!(
                    "found box bounds '{}', expected finite numbers with lo < hi",
                    self.line_buf
                )));
            }
            if triclinic && t.is_none() {
                return Err(self
                    .parse_error("a triclinic box bounds line needs three numbers 'lo hi tilt'"));
            }
            lo[d] = l;
            hi[d] = h;
            tilt[d] = t.unwrap_or(0.0);
        }
        Ok(Some(BoxBounds {
            triclinic,
            lo_bound: lo,
            hi_bound: hi,
            tilt,
            flags,
        }))
    }

    /// `ITEM: ATOMS ...` or `ITEM: ENTRIES ...`: the column names (None: the file ends
    /// before it).
    fn column_names(&mut self, first_line: u64, ts: Option<i64>) -> Result<Option<Vec<String>>> {
        if !self.header_line_before(first_line, ts, "the column names")? {
            return Ok(None);
        }
        let columns: Vec<String> = match header::item(&self.line_buf) {
            Some(t) if t.starts_with("ATOMS") || t.starts_with("ENTRIES") => {
                t.split_whitespace().skip(1).map(str::to_string).collect()
            }
            _ => {
                return Err(self.parse_error(format!(
                    "found '{}', expected 'ITEM: ATOMS ...' or 'ITEM: ENTRIES ...'",
                    self.line_buf
                )))
            }
        };
        if columns.is_empty() {
            return Err(self.parse_error("the column line names no columns"));
        }
        Ok(Some(columns))
    }

    /// Refuses a row count the file cannot hold: each row holds at least one character
    /// and one separator per column.
    fn check_rows_fit(&self, rows: usize, n_columns: usize, count_line: u64) -> Result<()> {
        let least_bytes = (rows as u128) * 2 * n_columns as u128;
        match self.text_bound.filter(|&b| least_bytes > b as u128) {
            Some(bound) => Err(Error::parse(
                &self.path,
                count_line,
                format!(
                    "the header says {rows} rows of {n_columns} columns, at least {least_bytes} bytes, \
                     more than the file can hold ({bound} bytes); a corrupt row count?"
                ),
            )),
            None => Ok(()),
        }
    }

    /// The frame's rows, newline-terminated, copied in blocks (None: the file ends
    /// before the last, the truncation recorded).
    fn frame_rows(&mut self, first_line: u64, header: &FrameHeader) -> Result<Option<Vec<u8>>> {
        let rows = header.rows;
        let mut body = Vec::with_capacity(
            rows.saturating_mul(16)
                .saturating_mul(header.columns.len())
                .min(MAX_BODY_PREALLOCATION),
        );
        let mut got = 0usize;
        while got < rows {
            let (path, line, hint) = (&self.path, self.line + got as u64, self.read_hint());
            let buf = self.input.fill_buf().map_err(|e| {
                Error::input(path, format!("read failed at line {}: {e}{hint}", line + 1))
            })?;
            if buf.is_empty() {
                self.line += got as u64;
                self.truncated(
                    first_line,
                    Some(header.timestep),
                    format!("the file ends after {got} of {rows} rows"),
                );
                return Ok(None);
            }
            let (take, found) = take_lines(buf, rows - got);
            body.extend_from_slice(&buf[..take]);
            got += found;
            self.input.consume(take);
        }
        Ok(Some(body))
    }
}

/// What a frame's header says.
struct FrameHeader {
    timestep: i64,
    rows: usize,
    /// 1-based line of the row count.
    count_line: u64,
    bounds: BoxBounds,
    columns: Vec<String>,
}

/// How much of `buf` a frame body takes when it still needs `wanted` (>= 1) rows: the
/// bytes up to and including the `wanted`-th newline (or all of `buf`), and the
/// newlines in them. Newlines are counted a block at a time (memchr's vectorised
/// count); only the block holding the last one is walked newline by newline, so the
/// cost per row is a few instructions instead of a call per newline.
fn take_lines(buf: &[u8], wanted: usize) -> (usize, usize) {
    const BLOCK: usize = 4096;
    debug_assert!(wanted >= 1);
    let mut found = 0usize;
    for (b, block) in buf.chunks(BLOCK).enumerate() {
        let n = memchr::memchr_iter(b'\n', block).count();
        if found + n >= wanted {
            let nl = memchr::memchr_iter(b'\n', block)
                .nth(wanted - found - 1)
                .expect("the block holds that many newlines");
            return (b * BLOCK + nl + 1, wanted);
        }
        found += n;
    }
    (buf.len(), found)
}

fn read_prefix(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) const TWO_FRAMES: &str = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS xy xz yz pp pp pp\n-1 10 -1\n0 8 0\n-0.5 0.5 0\nITEM: ATOMS id x y\n1 0.5 0.5\n2 1.5 0.5\nITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 8\n-0.5 0.5\nITEM: ATOMS id x y\n2 1.5 0.5\n1 0.5 0.5\n";

    fn reader(text: &str) -> DumpReader {
        DumpReader::from_reader(
            Path::new("mem.dump"),
            Box::new(std::io::Cursor::new(text.as_bytes().to_vec())),
        )
    }

    /// The bytes and newlines a body takes, against counting newline by newline, at
    /// every count and across block edges.
    #[test]
    fn take_lines_stops_at_the_wanted_newline() {
        let text: Vec<u8> = (0..3000)
            .flat_map(|k| format!("{k} {}\n", "x".repeat(k % 7)).into_bytes())
            .collect();
        let newlines: Vec<usize> = memchr::memchr_iter(b'\n', &text).collect();
        for wanted in (1..=newlines.len() + 5)
            .step_by(7)
            .chain([1, 2, newlines.len()])
        {
            let expected = match newlines.get(wanted - 1) {
                Some(&nl) => (nl + 1, wanted),
                None => (text.len(), newlines.len()),
            };
            assert_eq!(take_lines(&text, wanted), expected, "wanted {wanted}");
        }
        assert_eq!(take_lines(b"", 3), (0, 0));
        assert_eq!(take_lines(b"no newline", 1), (10, 0));
    }

    #[test]
    fn reads_frames_and_triclinic_bounds() {
        let mut r = reader(TWO_FRAMES);
        let f = r.next_frame().unwrap().unwrap();
        assert_eq!((f.timestep, f.rows, f.body_line), (0, 2, 10));
        let c = f.bounds.cell();
        // xlo = -1 - min(0, -1) = 0, xhi = 10 - max(0, -1) = 10.
        assert_eq!((c.origin[0], c.lx, c.xy), (0.0, 10.0, -1.0));
        let g = r.next_frame().unwrap().unwrap();
        assert_eq!((g.timestep, g.first_line), (10, 12));
        assert_eq!(g.body, b"2 1.5 0.5\n1 0.5 0.5\n");
        assert!(r.next_frame().unwrap().is_none());
        assert!(r.truncation().is_none());
    }

    #[test]
    fn truncated_last_frame_is_dropped_and_reported() {
        let cut = &TWO_FRAMES[..TWO_FRAMES.len() - 5];
        let mut r = reader(cut);
        assert!(r.next_frame().unwrap().is_some());
        assert!(r.next_frame().unwrap().is_none());
        let t = r.truncation().unwrap();
        assert_eq!((t.line, t.timestep), (12, Some(10)));
        assert!(t.message.contains("1 of 2 rows"), "{}", t.message);
    }

    #[test]
    fn errors_name_the_line() {
        let bad = TWO_FRAMES.replace(
            "ITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp",
            "ITEM: NUMBER OF ATOMS\nzwei\nITEM: BOX BOUNDS pp",
        );
        let mut r = reader(&bad);
        r.next_frame().unwrap();
        let e = r.next_frame().unwrap_err().to_string();
        assert!(e.starts_with("mem.dump:15:") && e.contains("zwei"), "{e}");
        let e = reader("").next_frame().unwrap_err().to_string();
        assert!(e.contains("empty file"), "{e}");
        let e = reader("hello\n").next_frame().unwrap_err().to_string();
        assert!(
            e.contains("mem.dump:1:") && e.contains("ITEM: TIMESTEP"),
            "{e}"
        );
    }

    /// A header count larger than the file can hold is a file:line error, not an
    /// allocation of that size (issue 13).
    #[test]
    fn impossible_row_counts_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        for count in ["9223372036854775807", "2147483648"] {
            let text = TWO_FRAMES.replacen("ATOMS\n2\n", &format!("ATOMS\n{count}\n"), 1);
            let plain = dir.path().join("atoms.dump");
            std::fs::write(&plain, &text).unwrap();
            let gz = dir.path().join("atoms.dump.gz");
            let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
            std::io::Write::write_all(&mut enc, text.as_bytes()).unwrap();
            std::fs::write(&gz, enc.finish().unwrap()).unwrap();
            let zst = dir.path().join("atoms.dump.zst");
            std::fs::write(&zst, zstd::encode_all(text.as_bytes(), 3).unwrap()).unwrap();
            for path in [plain, gz, zst] {
                let e = DumpReader::open(&path)
                    .unwrap()
                    .next_frame()
                    .unwrap_err()
                    .to_string();
                assert!(
                    e.contains(&format!("{}:4:", path.display()))
                        && e.contains(count)
                        && e.contains("more than the file can hold"),
                    "{e}"
                );
            }
        }
    }

    /// zstd dumps, as our decks write them (one zstd frame per dump frame, concatenated),
    /// read as the same frames as the plain text, whatever the file is called; a cut
    /// stream is a file error naming zstd, not a silent short read.
    #[test]
    fn zstd_multi_frame_streams_read_like_plain_text() {
        let dir = tempfile::tempdir().unwrap();
        let (one, two) = TWO_FRAMES.split_at(TWO_FRAMES.find("ITEM: TIMESTEP\n10").unwrap());
        let mut bytes = zstd::encode_all(one.as_bytes(), 1).unwrap();
        bytes.extend(zstd::encode_all(two.as_bytes(), 19).unwrap());
        let (plain, zst) = (dir.path().join("a.dump"), dir.path().join("a.dump"));
        std::fs::write(&plain, TWO_FRAMES).unwrap();
        let frames = |path: &Path| {
            let mut r = DumpReader::open(path).unwrap();
            let mut out = Vec::new();
            while let Some(f) = r.next_frame().unwrap() {
                out.push(format!("{f:?}"));
            }
            out
        };
        let want = frames(&plain);
        assert_eq!(want.len(), 2);
        // The same name: detection is by the magic number.
        std::fs::write(&zst, &bytes).unwrap();
        assert_eq!(frames(&zst), want);
        std::fs::write(&zst, &bytes[..bytes.len() - 7]).unwrap();
        let mut r = DumpReader::open(&zst).unwrap();
        let e = (|| -> Result<()> {
            while r.next_frame()?.is_some() {}
            Ok(())
        })();
        let e = e.map(|_| r.truncation().is_some());
        assert!(
            matches!(&e, Err(err) if err.to_string().contains("zstd"))
                || e.as_ref().is_ok_and(|t| *t),
            "{e:?}"
        );
    }

    /// A plain file that is not text says so instead of blaming gzip.
    #[test]
    fn binary_files_are_not_called_gzip() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pairs.dump");
        std::fs::write(&path, [b'I', 0xff, 0xfe, 0x00, 0x9c, b'\n']).unwrap();
        let e = DumpReader::open(&path)
            .unwrap()
            .next_frame()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("pairs.dump:1:") && e.contains("neither a LAMMPS text dump nor gzip"),
            "{e}"
        );
        assert!(!e.contains("gzip stream"), "{e}");
    }
}
