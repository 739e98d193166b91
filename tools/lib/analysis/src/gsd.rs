//! The GSD file layer (version 2.0), written and read here without the gsd library.
//!
//! GSD (General Simulation Data, the HOOMD-blue format that OVITO reads; file-layer
//! specification "File layer, version 2.x" of the gsd documentation) stores named
//! N x M arrays per frame. Layout, all integers little-endian:
//!
//! ```text
//! header (256 bytes, at 0)  u64 magic = 0x65DF65DF65DF65DF, u64 index_location,
//!                           u64 index_allocated_entries, u64 namelist_location,
//!                           u64 namelist_allocated_entries (in 64-byte segments),
//!                           u32 schema_version, u32 gsd_version (0xaaaabbbb = aaaa.bbbb),
//!                           char application[64], char schema[64], char reserved[80]
//! data chunks               raw N x M arrays, C order (M fastest)
//! index block               32-byte entries: u64 frame, u64 N, i64 location, u32 M,
//!                           u16 id (name index), u8 type, u8 flags (0); sorted by
//!                           frame, then id; the first entry with location 0 ends it
//! namelist block            names, each ended by a 0 byte; an empty name ends it;
//!                           padded with 0 to whole 64-byte segments
//! ```
//!
//! Types: 1 u8, 2 u16, 3 u32, 4 u64, 5 i8, 6 i16, 7 i32, 8 i64, 9 f32, 10 f64.
//! [`GsdWriter`] collects the frames in memory and writes the file at once
//! (atomically, [`oobleck_formats::write_atomically`]), with one spare zeroed index entry;
//! [`GsdFile::read`] is an independent reader used by the tests and by anyone
//! checking a file.

use std::collections::HashMap;
use std::path::Path;

use oobleck_formats::{write_atomically, IoError};

/// Magic number at the start of a GSD file.
pub const MAGIC: u64 = 0x65DF_65DF_65DF_65DF;
/// File-layer version written: 2.0.
pub const GSD_VERSION: u32 = 2 << 16;
/// Size of the header.
pub const HEADER_SIZE: usize = 256;
/// Size of an index entry.
pub const ENTRY_SIZE: usize = 32;
/// Namelist segment size.
pub const NAME_SEGMENT: usize = 64;

/// Element type of a chunk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum GsdType {
    /// uint8
    U8 = 1,
    /// uint16
    U16 = 2,
    /// uint32
    U32 = 3,
    /// uint64
    U64 = 4,
    /// int8
    I8 = 5,
    /// int16
    I16 = 6,
    /// int32
    I32 = 7,
    /// int64
    I64 = 8,
    /// float32
    F32 = 9,
    /// float64
    F64 = 10,
}

impl GsdType {
    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            GsdType::U8 | GsdType::I8 => 1,
            GsdType::U16 | GsdType::I16 => 2,
            GsdType::U32 | GsdType::I32 | GsdType::F32 => 4,
            GsdType::U64 | GsdType::I64 | GsdType::F64 => 8,
        }
    }
    fn from_code(c: u8) -> Option<Self> {
        use GsdType::*;
        [U8, U16, U32, U64, I8, I16, I32, I64, F32, F64].into_iter().find(|t| *t as u8 == c)
    }
}

/// A chunk about to be written: name, type, N, M and its bytes.
struct PendingChunk {
    frame: u64,
    id: u16,
    n: u64,
    m: u32,
    ty: GsdType,
    location: u64,
}

/// Builds a GSD file in memory.
pub struct GsdWriter {
    application: String,
    schema: String,
    schema_version: u32,
    data: Vec<u8>,
    names: Vec<String>,
    ids: HashMap<String, u16>,
    entries: Vec<PendingChunk>,
    frame: u64,
}

impl GsdWriter {
    /// A new file for `application` with the given schema name and version (major, minor).
    pub fn new(application: &str, schema: &str, schema_version: (u16, u16)) -> Self {
        GsdWriter {
            application: application.chars().take(63).collect(),
            schema: schema.chars().take(63).collect(),
            schema_version: ((schema_version.0 as u32) << 16) | schema_version.1 as u32,
            data: vec![0; HEADER_SIZE],
            names: Vec::new(),
            ids: HashMap::new(),
            entries: Vec::new(),
            frame: 0,
        }
    }

    /// Add a chunk of `n` x `m` elements to the current frame (`bytes` little-endian,
    /// `n m size(ty)` long). Empty chunks are not written.
    ///
    /// # Panics
    /// If the byte count does not match, or a name is repeated within a frame.
    pub fn chunk(&mut self, name: &str, ty: GsdType, n: u64, m: u32, bytes: &[u8]) {
        assert_eq!(bytes.len() as u64, n * m as u64 * ty.size() as u64, "GSD chunk {name}: byte count");
        if n == 0 || m == 0 {
            return;
        }
        let next = self.names.len() as u16;
        let id = *self.ids.entry(name.to_string()).or_insert(next);
        if id == next {
            self.names.push(name.to_string());
        }
        assert!(!self.entries.iter().any(|e| e.frame == self.frame && e.id == id), "GSD chunk {name} twice in a frame");
        let location = self.data.len() as u64;
        self.data.extend_from_slice(bytes);
        self.entries.push(PendingChunk { frame: self.frame, id, n, m, ty, location });
    }

    /// Convenience: f32 values as an n x m chunk.
    pub fn f32s(&mut self, name: &str, m: u32, v: &[f32]) {
        let b: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.chunk(name, GsdType::F32, (v.len() / m as usize) as u64, m, &b);
    }
    /// Convenience: u32 values as an n x m chunk.
    pub fn u32s(&mut self, name: &str, m: u32, v: &[u32]) {
        let b: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.chunk(name, GsdType::U32, (v.len() / m as usize) as u64, m, &b);
    }
    /// Convenience: i32 values as an n x m chunk.
    pub fn i32s(&mut self, name: &str, m: u32, v: &[i32]) {
        let b: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.chunk(name, GsdType::I32, (v.len() / m as usize) as u64, m, &b);
    }
    /// Convenience: f64 values as an n x m chunk.
    pub fn f64s(&mut self, name: &str, m: u32, v: &[f64]) {
        let b: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.chunk(name, GsdType::F64, (v.len() / m as usize) as u64, m, &b);
    }
    /// Convenience: a list of strings as an int8 chunk, one 0-padded row per string
    /// (the HOOMD schema's `*/types`).
    pub fn strings(&mut self, name: &str, v: &[String]) {
        let width = v.iter().map(|s| s.len()).max().unwrap_or(0) + 1;
        let mut b = vec![0u8; width * v.len()];
        for (k, s) in v.iter().enumerate() {
            b[k * width..k * width + s.len()].copy_from_slice(s.as_bytes());
        }
        self.chunk(name, GsdType::I8, v.len() as u64, width as u32, &b);
    }

    /// End the current frame.
    pub fn end_frame(&mut self) {
        self.frame += 1;
    }

    /// Frames ended so far.
    pub fn frames(&self) -> u64 {
        self.frame
    }

    /// Write the file (index, namelist, header) atomically at `path`. Chunks added
    /// after the last [`GsdWriter::end_frame`] are dropped.
    pub fn write(mut self, path: &Path) -> Result<(), IoError> {
        let frames = self.frame;
        self.entries.retain(|e| e.frame < frames);
        // names only of the chunks kept, ids renumbered in order of first use
        let mut remap = vec![u16::MAX; self.names.len()];
        let mut kept_names = Vec::new();
        for e in self.entries.iter_mut() {
            let old = e.id as usize;
            if remap[old] == u16::MAX {
                remap[old] = kept_names.len() as u16;
                kept_names.push(self.names[old].clone());
            }
            e.id = remap[old];
        }
        self.names = kept_names;
        self.entries.sort_by_key(|e| (e.frame, e.id));
        let index_location = self.data.len() as u64;
        let allocated = self.entries.len() as u64 + 1;
        for e in &self.entries {
            self.data.extend_from_slice(&e.frame.to_le_bytes());
            self.data.extend_from_slice(&e.n.to_le_bytes());
            self.data.extend_from_slice(&(e.location as i64).to_le_bytes());
            self.data.extend_from_slice(&e.m.to_le_bytes());
            self.data.extend_from_slice(&e.id.to_le_bytes());
            self.data.push(e.ty as u8);
            self.data.push(0);
        }
        self.data.extend_from_slice(&[0u8; ENTRY_SIZE]);
        let namelist_location = self.data.len() as u64;
        let mut names: Vec<u8> = Vec::new();
        for n in &self.names {
            names.extend_from_slice(n.as_bytes());
            names.push(0);
        }
        names.push(0);
        let segments = names.len().div_ceil(NAME_SEGMENT);
        names.resize(segments * NAME_SEGMENT, 0);
        self.data.extend_from_slice(&names);
        let mut h = Vec::with_capacity(HEADER_SIZE);
        for v in [MAGIC, index_location, allocated, namelist_location, segments as u64] {
            h.extend_from_slice(&v.to_le_bytes());
        }
        h.extend_from_slice(&self.schema_version.to_le_bytes());
        h.extend_from_slice(&GSD_VERSION.to_le_bytes());
        for text in [&self.application, &self.schema] {
            let mut field = [0u8; 64];
            field[..text.len()].copy_from_slice(text.as_bytes());
            h.extend_from_slice(&field);
        }
        h.resize(HEADER_SIZE, 0);
        self.data[..HEADER_SIZE].copy_from_slice(&h);
        let data = self.data;
        write_atomically(path, |tmp| std::fs::write(tmp, &data).map_err(|e| IoError::io(tmp, e)))
    }
}

/// An index entry read back.
#[derive(Clone, Debug, PartialEq)]
pub struct GsdEntry {
    /// Frame.
    pub frame: u64,
    /// Rows.
    pub n: u64,
    /// Columns.
    pub m: u32,
    /// Element type.
    pub ty: GsdType,
    /// Name.
    pub name: String,
    /// Offset of the data.
    pub location: u64,
}

/// A GSD file read into memory.
#[derive(Clone, Debug)]
pub struct GsdFile {
    /// File-layer version (0xaaaabbbb).
    pub gsd_version: u32,
    /// Schema version.
    pub schema_version: u32,
    /// Application name.
    pub application: String,
    /// Schema name.
    pub schema: String,
    /// Chunk names in id order.
    pub names: Vec<String>,
    /// Index entries in file order.
    pub entries: Vec<GsdEntry>,
    bytes: Vec<u8>,
}

fn text(b: &[u8]) -> String {
    let end = b.iter().position(|c| *c == 0).unwrap_or(b.len());
    String::from_utf8_lossy(&b[..end]).into_owned()
}

impl GsdFile {
    /// Read and check a version 2 GSD file; errors name the file and what is wrong.
    pub fn read(path: &Path) -> Result<Self, IoError> {
        let bytes = std::fs::read(path).map_err(|e| IoError::io(path, e))?;
        Self::from_bytes(path, bytes)
    }

    /// Parse the content of a GSD file (`path` only names it in errors).
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<Self, IoError> {
        let bad = |what: &str, reason: String| IoError::Invalid { file: path.into(), object: what.into(), reason };
        if bytes.len() < HEADER_SIZE {
            return Err(bad("header", format!("file of {} bytes is shorter than the 256-byte header", bytes.len())));
        }
        let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
        let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
        if u64_at(0) != MAGIC {
            return Err(bad("header", "not a GSD file (wrong magic number)".into()));
        }
        let (index_location, allocated, namelist_location, segments) =
            (u64_at(8) as usize, u64_at(16) as usize, u64_at(24) as usize, u64_at(32) as usize);
        let (schema_version, gsd_version) = (u32_at(40), u32_at(44));
        if gsd_version >> 16 != 2 {
            return Err(bad(
                "header",
                format!("file-layer version {}.{} (this reader knows 2.x)", gsd_version >> 16, gsd_version & 0xffff),
            ));
        }
        let index_end = index_location.saturating_add(allocated.saturating_mul(ENTRY_SIZE));
        let names_end = namelist_location.saturating_add(segments.saturating_mul(NAME_SEGMENT));
        if index_end > bytes.len() || names_end > bytes.len() {
            return Err(bad("header", "index or namelist block beyond the end of the file".into()));
        }
        let mut names = Vec::new();
        let block = &bytes[namelist_location..names_end];
        let mut at = 0;
        while at < block.len() && block[at] != 0 {
            let len = block[at..].iter().position(|c| *c == 0).ok_or_else(|| bad("namelist", "unterminated name".into()))?;
            names.push(String::from_utf8_lossy(&block[at..at + len]).into_owned());
            at += len + 1;
        }
        let mut entries = Vec::new();
        let mut last = (0u64, 0u16);
        for k in 0..allocated {
            let o = index_location + k * ENTRY_SIZE;
            let location = u64_at(o + 16);
            if location == 0 {
                break;
            }
            let (frame, n, m) = (u64_at(o), u64_at(o + 8), u32_at(o + 24));
            let id = u16::from_le_bytes([bytes[o + 28], bytes[o + 29]]);
            let ty =
                GsdType::from_code(bytes[o + 30]).ok_or_else(|| bad("index", format!("entry {k} has unknown type {}", bytes[o + 30])))?;
            if bytes[o + 31] != 0 {
                return Err(bad("index", format!("entry {k} has flags {}", bytes[o + 31])));
            }
            let name = names
                .get(id as usize)
                .cloned()
                .ok_or_else(|| bad("index", format!("entry {k} has name id {id}, the namelist holds {}", names.len())))?;
            if k > 0 && (frame, id) <= last {
                return Err(bad("index", format!("entry {k} is not sorted by frame, then name id")));
            }
            last = (frame, id);
            let size = n as u128 * m as u128 * ty.size() as u128;
            if location as u128 + size > bytes.len() as u128 {
                return Err(bad("index", format!("entry {k} ({name}) reaches beyond the end of the file")));
            }
            entries.push(GsdEntry { frame, n, m, ty, name, location });
        }
        Ok(GsdFile {
            gsd_version,
            schema_version,
            application: text(&bytes[48..112]),
            schema: text(&bytes[112..176]),
            names,
            entries,
            bytes,
        })
    }

    /// Number of frames (last entry's frame + 1).
    pub fn frames(&self) -> u64 {
        self.entries.last().map_or(0, |e| e.frame + 1)
    }

    /// The entry and raw bytes of chunk `name` in `frame`.
    pub fn chunk(&self, frame: u64, name: &str) -> Option<(&GsdEntry, &[u8])> {
        let e = self.entries.iter().find(|e| e.frame == frame && e.name == name)?;
        let size = e.n as usize * e.m as usize * e.ty.size();
        Some((e, &self.bytes[e.location as usize..e.location as usize + size]))
    }

    /// Chunk as f32 values (None when absent or of another type).
    pub fn f32s(&self, frame: u64, name: &str) -> Option<Vec<f32>> {
        let (e, b) = self.chunk(frame, name)?;
        (e.ty == GsdType::F32).then(|| b.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect())
    }
    /// Chunk as u32 values.
    pub fn u32s(&self, frame: u64, name: &str) -> Option<Vec<u32>> {
        let (e, b) = self.chunk(frame, name)?;
        (e.ty == GsdType::U32).then(|| b.chunks_exact(4).map(|c| u32::from_le_bytes(c.try_into().unwrap())).collect())
    }
    /// Chunk as u64 values.
    pub fn u64s(&self, frame: u64, name: &str) -> Option<Vec<u64>> {
        let (e, b) = self.chunk(frame, name)?;
        (e.ty == GsdType::U64).then(|| b.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().unwrap())).collect())
    }
    /// Chunk as f64 values.
    pub fn f64s(&self, frame: u64, name: &str) -> Option<Vec<f64>> {
        let (e, b) = self.chunk(frame, name)?;
        (e.ty == GsdType::F64).then(|| b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect())
    }
    /// A `*/types` chunk as strings.
    pub fn strings(&self, frame: u64, name: &str) -> Option<Vec<String>> {
        let (e, b) = self.chunk(frame, name)?;
        (e.ty == GsdType::I8 || e.ty == GsdType::U8).then(|| b.chunks_exact(e.m as usize).map(text).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writer_and_reader_round_trip_and_layout() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.gsd");
        let mut w = GsdWriter::new("test", "hoomd", (1, 4));
        for f in 0..3u32 {
            // names introduced in a different order in frame 1 still sort by id
            if f == 1 {
                w.u32s("b", 2, &[f, f + 1]);
                w.f32s("a", 3, &[1.0, 2.0, 3.0 + f as f32]);
            } else {
                w.f32s("a", 3, &[1.0, 2.0, 3.0 + f as f32]);
                w.u32s("b", 2, &[f, f + 1]);
            }
            w.strings("types", &["A".into(), "BB".into()]);
            w.end_frame();
        }
        w.f32s("dropped", 1, &[1.0]);
        w.write(&path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[0..8], &MAGIC.to_le_bytes());
        assert_eq!(u32::from_le_bytes(bytes[44..48].try_into().unwrap()), 0x0002_0000);
        let r = GsdFile::read(&path).unwrap();
        assert_eq!(r.frames(), 3);
        assert_eq!(r.schema, "hoomd");
        assert_eq!(r.names, vec!["a", "b", "types"]);
        assert_eq!(r.entries.len(), 9);
        assert_eq!(r.f32s(2, "a").unwrap(), vec![1.0, 2.0, 5.0]);
        assert_eq!(r.u32s(1, "b").unwrap(), vec![1, 2]);
        assert_eq!(r.strings(0, "types").unwrap(), vec!["A", "BB"]);
        assert!(r.chunk(0, "dropped").is_none());
        let index_location = u64::from_le_bytes(bytes[8..16].try_into().unwrap()) as usize;
        assert_eq!(
            bytes[index_location + 9 * ENTRY_SIZE..index_location + 10 * ENTRY_SIZE],
            [0u8; 32],
            "spare zeroed entry ends the index"
        );
        std::fs::write(&path, &bytes[..100]).unwrap();
        assert!(GsdFile::read(&path).unwrap_err().to_string().contains("header"));
    }

    /// The reader never panics on damaged files: every byte of a small file flipped in
    /// turn, and every truncation, gives a file or an error.
    #[test]
    fn damaged_files_give_errors_not_panics() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.gsd");
        let mut w = GsdWriter::new("test", "hoomd", (1, 4));
        w.u32s("particles/N", 1, &[2]);
        w.f32s("particles/position", 3, &[0.0; 6]);
        w.end_frame();
        w.write(&path).unwrap();
        let good = std::fs::read(&path).unwrap();
        let bad = dir.path().join("bad.gsd");
        for k in 0..good.len() {
            for mask in [0x01u8, 0x80, 0xff] {
                let mut b = good.clone();
                b[k] ^= mask;
                let _ = GsdFile::from_bytes(&bad, b);
            }
        }
        for len in 0..good.len() {
            let r = GsdFile::from_bytes(&bad, good[..len].to_vec());
            assert!(r.is_err() || len > good.len() - 64, "truncated to {len}");
        }
    }
}
