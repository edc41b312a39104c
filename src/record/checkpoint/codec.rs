//! The checkpoint's byte encoding: little-endian integers, f64 as its bits (`to_bits`, so every
//! value, NaN payloads and signed zeros included, comes back to the bit), lengths before
//! sequences. A reader that runs out of bytes, or finds a length or tag that cannot be, is an
//! error, never a panic: a checkpoint is input like any other.

use glam::{DMat3, DVec3};

#[derive(Default)]
pub struct Enc {
    pub buf: Vec<u8>,
}

impl Enc {
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn usize(&mut self, v: usize) {
        self.u64(v as u64);
    }
    pub fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn str(&mut self, v: &str) {
        self.usize(v.len());
        self.buf.extend_from_slice(v.as_bytes());
    }
    pub fn opt<T>(&mut self, v: Option<T>, put: impl FnOnce(&mut Enc, T)) {
        self.bool(v.is_some());
        if let Some(v) = v {
            put(self, v);
        }
    }
    pub fn seq<T>(&mut self, v: &[T], mut put: impl FnMut(&mut Enc, &T)) {
        self.usize(v.len());
        for x in v {
            put(self, x);
        }
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.usize(v.len());
        self.buf.reserve(8 * v.len());
        for x in v {
            self.f64(*x);
        }
    }
    pub fn vec3(&mut self, v: DVec3) {
        self.f64(v.x);
        self.f64(v.y);
        self.f64(v.z);
    }
    pub fn vec3s(&mut self, v: &[DVec3]) {
        self.usize(v.len());
        self.buf.reserve(24 * v.len());
        for x in v {
            self.vec3(*x);
        }
    }
    pub fn mat3s(&mut self, v: &[DMat3]) {
        self.usize(v.len());
        for m in v {
            m.to_cols_array().iter().for_each(|x| self.f64(*x));
        }
    }
}

pub struct Dec<'a> {
    bytes: &'a [u8],
    at: usize,
}

pub type Res<T> = Result<T, String>;

impl<'a> Dec<'a> {
    pub fn new(bytes: &'a [u8]) -> Dec<'a> {
        Dec { bytes, at: 0 }
    }

    /// How many bytes are left.
    pub fn rest(&self) -> usize {
        self.bytes.len() - self.at
    }

    /// Whether every byte was read (a checkpoint with bytes left over is not of this format).
    pub fn finished(&self) -> bool {
        self.at == self.bytes.len()
    }

    fn take(&mut self, n: usize) -> Res<&'a [u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| format!("cut short at byte {} (wanted {n} more)", self.at))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    pub fn u8(&mut self) -> Res<u8> {
        Ok(self.take(1)?[0])
    }
    pub fn u32(&mut self) -> Res<u32> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    pub fn u64(&mut self) -> Res<u64> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    pub fn usize(&mut self) -> Res<usize> {
        let v = self.u64()?;
        usize::try_from(v).map_err(|_| format!("a count of {v} at byte {}", self.at))
    }
    /// A sequence's length, refused when its items (`item` bytes at least each) could not fit
    /// in what is left: a bad length never asks for a huge allocation.
    pub fn count(&mut self, item: usize) -> Res<usize> {
        let n = self.usize()?;
        let left = self.bytes.len() - self.at;
        if n.saturating_mul(item.max(1)) > left {
            return Err(format!("a length of {n} at byte {} past the end", self.at));
        }
        Ok(n)
    }
    pub fn bool(&mut self) -> Res<bool> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("{b} is not a bool at byte {}", self.at - 1)),
        }
    }
    pub fn f64(&mut self) -> Res<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn str(&mut self) -> Res<String> {
        let n = self.count(1)?;
        let b = self.take(n)?;
        String::from_utf8(b.to_vec()).map_err(|e| format!("a string: {e}"))
    }
    pub fn opt<T>(&mut self, get: impl FnOnce(&mut Dec<'a>) -> Res<T>) -> Res<Option<T>> {
        Ok(if self.bool()? { Some(get(self)?) } else { None })
    }
    pub fn seq<T>(&mut self, mut get: impl FnMut(&mut Dec<'a>) -> Res<T>) -> Res<Vec<T>> {
        let n = self.count(1)?;
        (0..n).map(|_| get(self)).collect()
    }
    pub fn f64s(&mut self) -> Res<Vec<f64>> {
        let n = self.count(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    pub fn vec3(&mut self) -> Res<DVec3> {
        Ok(DVec3::new(self.f64()?, self.f64()?, self.f64()?))
    }
    pub fn vec3s(&mut self) -> Res<Vec<DVec3>> {
        let n = self.count(24)?;
        (0..n).map(|_| self.vec3()).collect()
    }
    pub fn mat3s(&mut self) -> Res<Vec<DMat3>> {
        let n = self.count(72)?;
        (0..n)
            .map(|_| {
                let mut a = [0.0; 9];
                for x in &mut a {
                    *x = self.f64()?;
                }
                Ok(DMat3::from_cols_array(&a))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_value_comes_back_to_the_bit_and_a_short_input_is_an_error() {
        let odd = [
            0.1,
            -0.0,
            f64::NAN,
            f64::from_bits(0x7ff8_dead_beef_0001),
            f64::INFINITY,
            f64::MIN_POSITIVE / 3.0,
        ];
        let mut e = Enc::default();
        e.u8(7);
        e.u32(u32::MAX);
        e.u64(1 << 60);
        e.bool(true);
        e.f64s(&odd);
        e.str("dryness state 2, X/X0 0.7 — µm");
        e.opt(Some(2.5), Enc::f64);
        e.opt(None::<f64>, Enc::f64);
        e.vec3s(&[DVec3::new(1.0, -2.0, f64::NAN)]);
        e.mat3s(&[DMat3::from_cols_array(&[
            1., 2., 3., 4., 5., 6., 7., 8., 9.,
        ])]);
        e.seq(&["a".to_string(), String::new()], |e, s| e.str(s));
        let mut d = Dec::new(&e.buf);
        assert_eq!(d.u8().unwrap(), 7);
        assert_eq!(d.u32().unwrap(), u32::MAX);
        assert_eq!(d.u64().unwrap(), 1 << 60);
        assert!(d.bool().unwrap());
        let back: Vec<u64> = d.f64s().unwrap().iter().map(|x| x.to_bits()).collect();
        assert_eq!(back, odd.map(f64::to_bits));
        assert_eq!(d.str().unwrap(), "dryness state 2, X/X0 0.7 — µm");
        assert_eq!(d.opt(Dec::f64).unwrap(), Some(2.5));
        assert_eq!(d.opt(Dec::f64).unwrap(), None);
        let v = d.vec3s().unwrap();
        assert_eq!((v[0].x, v[0].y, v[0].z.is_nan()), (1.0, -2.0, true));
        assert_eq!(d.mat3s().unwrap()[0].to_cols_array()[7], 8.0);
        assert_eq!(d.seq(Dec::str).unwrap(), ["a", ""]);
        assert!(d.finished());
        // every cut of the bytes is refused, never a panic or a huge allocation
        for cut in 0..e.buf.len() {
            let mut d = Dec::new(&e.buf[..cut]);
            let r = (|| -> Res<()> {
                d.u8()?;
                d.u32()?;
                d.u64()?;
                d.bool()?;
                d.f64s()?;
                d.str()?;
                d.opt(Dec::f64)?;
                d.opt(Dec::f64)?;
                d.vec3s()?;
                d.mat3s()?;
                d.seq(Dec::str)?;
                Ok(())
            })();
            assert!(r.is_err(), "a cut at {cut} read as whole");
        }
        let mut huge = Enc::default();
        huge.u64(u64::MAX / 2);
        assert!(Dec::new(&huge.buf).f64s().is_err());
        assert!(Dec::new(&[2]).bool().is_err());
    }
}
