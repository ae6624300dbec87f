//! Restart files: the complete dynamic state of a run as versioned little-endian bytes (docs/restart.md).
//!
//! Layout: `MAGIC`, format version (u32), payload length (u64), FNV-1a 64 checksum of the
//! payload (u64), payload. The payload is a flat sequence of f64 (bit patterns, so a resumed run
//! continues with exactly the same numbers), u64 and length-prefixed vectors, written and read
//! in the same order by each owner of state (engine, front, drying programme).

use nalgebra::Vector2;

use crate::error::{Error, Result};

type V2 = Vector2<f64>;

pub const MAGIC: &[u8; 16] = b"DRYSUSP-RESTART\0";
/// Bumped whenever the payload changes; an older file is refused, not misread.
pub const FORMAT_VERSION: u32 = 3;

/// FNV-1a, 64 bit: detects a damaged file (not an adversary).
pub fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

fn corrupt(message: impl Into<String>) -> Error {
    Error::invalid("restart", message)
}

/// Appends values to a payload.
#[derive(Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    pub fn new() -> Self {
        Writer::default()
    }
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn bool(&mut self, v: bool) {
        self.u64(v as u64);
    }
    pub fn i64(&mut self, v: i64) {
        self.u64(v as u64);
    }
    pub fn v2(&mut self, v: V2) {
        self.f64(v.x);
        self.f64(v.y);
    }
    pub fn opt_f64(&mut self, v: Option<f64>) {
        self.bool(v.is_some());
        self.f64(v.unwrap_or(0.0));
    }
    pub fn opt_u64(&mut self, v: Option<u64>) {
        self.bool(v.is_some());
        self.u64(v.unwrap_or(0));
    }
    pub fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.len(v.len());
        v.iter().for_each(|&x| self.f64(x));
    }
    pub fn v2s(&mut self, v: &[V2]) {
        self.len(v.len());
        v.iter().for_each(|&x| self.v2(x));
    }
    pub fn usizes(&mut self, v: &[usize]) {
        self.len(v.len());
        v.iter().for_each(|&x| self.u64(x as u64));
    }
    pub fn bytes(&mut self, v: &[u8]) {
        self.len(v.len());
        self.buf.extend_from_slice(v);
    }
    /// The payload alone (a section nested in another with [`Writer::bytes`]).
    pub fn into_raw(self) -> Vec<u8> {
        self.buf
    }
    /// The whole file: header, then the payload.
    pub fn finish(self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.buf.len() + 36);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(self.buf.len() as u64).to_le_bytes());
        out.extend_from_slice(&checksum(&self.buf).to_le_bytes());
        out.extend_from_slice(&self.buf);
        out
    }
}

/// Reads a payload back; every read checks the length, so a short file is an error.
#[derive(Clone)]
pub struct Reader<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// Checks the header and the checksum of a whole file.
    pub fn open(file: &'a [u8]) -> Result<Self> {
        if file.len() < 36 || &file[..16] != MAGIC {
            return Err(corrupt("not a drysusp restart file (no header)"));
        }
        let version = u32::from_le_bytes(file[16..20].try_into().unwrap());
        if version != FORMAT_VERSION {
            return Err(corrupt(format!(
                "format version {version}, this drysusp reads version {FORMAT_VERSION}"
            )));
        }
        let len = u64::from_le_bytes(file[20..28].try_into().unwrap());
        let sum = u64::from_le_bytes(file[28..36].try_into().unwrap());
        let payload = &file[36..];
        if payload.len() as u64 != len {
            return Err(corrupt(format!(
                "truncated or damaged: {} payload bytes, the header says {len}",
                payload.len()
            )));
        }
        if checksum(payload) != sum {
            return Err(corrupt("damaged: the checksum does not match"));
        }
        Ok(Reader { data: payload, at: 0 })
    }
    /// A nested payload (no header).
    pub fn raw(data: &'a [u8]) -> Self {
        Reader { data, at: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if self.data.len() - self.at < n {
            return Err(corrupt("truncated: the state ends early"));
        }
        let s = &self.data[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    pub fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn bool(&mut self) -> Result<bool> {
        match self.u64()? {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(corrupt(format!("inconsistent: flag {v}"))),
        }
    }
    pub fn i64(&mut self) -> Result<i64> {
        Ok(self.u64()? as i64)
    }
    pub fn v2(&mut self) -> Result<V2> {
        Ok(V2::new(self.f64()?, self.f64()?))
    }
    pub fn opt_f64(&mut self) -> Result<Option<f64>> {
        let some = self.bool()?;
        let v = self.f64()?;
        Ok(some.then_some(v))
    }
    pub fn opt_u64(&mut self) -> Result<Option<u64>> {
        let some = self.bool()?;
        let v = self.u64()?;
        Ok(some.then_some(v))
    }
    /// A length, checked against the bytes left (each element takes at least `min_bytes`).
    pub fn len(&mut self, min_bytes: usize) -> Result<usize> {
        let n = self.u64()?;
        let left = (self.data.len() - self.at) as u64;
        if n.saturating_mul(min_bytes.max(1) as u64) > left {
            return Err(corrupt(format!("inconsistent: a list of {n} items in {left} bytes")));
        }
        Ok(n as usize)
    }
    pub fn f64s(&mut self) -> Result<Vec<f64>> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    pub fn v2s(&mut self) -> Result<Vec<V2>> {
        let n = self.len(16)?;
        (0..n).map(|_| self.v2()).collect()
    }
    pub fn usizes(&mut self) -> Result<Vec<usize>> {
        let n = self.len(8)?;
        (0..n).map(|_| Ok(self.u64()? as usize)).collect()
    }
    pub fn bytes(&mut self) -> Result<Vec<u8>> {
        let n = self.len(1)?;
        Ok(self.take(n)?.to_vec())
    }
    /// A tag that must equal `expected` (marks the sections, so a misaligned read fails).
    pub fn expect(&mut self, expected: u64, what: &str) -> Result<()> {
        let v = self.u64()?;
        if v != expected {
            return Err(corrupt(format!("inconsistent: the {what} section is missing")));
        }
        Ok(())
    }
    /// Fails unless every byte was read.
    pub fn end(&self) -> Result<()> {
        if self.at != self.data.len() {
            return Err(corrupt(format!(
                "inconsistent: {} bytes left over",
                self.data.len() - self.at
            )));
        }
        Ok(())
    }
}

/// A fingerprint of what a run was built from (inputs and settings, not the thread count), so
/// that a restart file is only applied to the run it came from.
pub fn fingerprint(parts: &[&[u8]]) -> u64 {
    let mut all = Vec::new();
    for p in parts {
        all.extend_from_slice(&(p.len() as u64).to_le_bytes());
        all.extend_from_slice(p);
    }
    checksum(&all)
}

/// The bit patterns of `values` as bytes (for [`fingerprint`]).
pub fn f64_bytes(values: impl IntoIterator<Item = f64>) -> Vec<u8> {
    values.into_iter().flat_map(|v| v.to_bits().to_le_bytes()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_damage() {
        let mut w = Writer::new();
        w.f64(-0.0);
        w.f64(f64::NAN);
        w.opt_f64(Some(1.5));
        w.v2s(&[V2::new(1.0, 2.0)]);
        w.bytes(b"note");
        let file = w.finish();
        let mut r = Reader::open(&file).unwrap();
        assert_eq!(r.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert!(r.f64().unwrap().is_nan());
        assert_eq!(r.opt_f64().unwrap(), Some(1.5));
        assert_eq!(r.v2s().unwrap(), vec![V2::new(1.0, 2.0)]);
        assert_eq!(r.bytes().unwrap(), b"note");
        r.end().unwrap();
        assert!(r.u64().is_err());
        let mut bad = file.clone();
        *bad.last_mut().unwrap() ^= 1;
        assert!(Reader::open(&bad).is_err());
        assert!(Reader::open(&file[..file.len() - 1]).is_err());
        assert!(Reader::open(b"garbage").is_err());
    }
}
