//! The fuzz input ([`Input`]) read as bytes, integers, reals and step sizes.

/// Reads the fuzz input; past its end every read is 0.
pub struct Input<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Input<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, at: 0 }
    }
    pub fn done(&self) -> bool {
        self.at >= self.data.len()
    }
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    /// A real: mostly one of the values that matter to this FMU, sometimes raw bits.
    pub fn real(&mut self) -> f64 {
        const SPECIAL: [f64; 24] = [
            0.0,
            -0.0,
            1e-12,
            1e-3,
            0.01,
            0.1,
            0.17,
            0.2,
            1.0,
            3.0,
            std::f64::consts::PI,
            -1.0,
            1e6,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            2.0 / 3.0,
            1e-9,
            0.2 / 3.0,
            -1e300,
        ];
        match self.u8() {
            b @ 0..=191 => SPECIAL[usize::from(b) % SPECIAL.len()],
            _ => f64::from_bits(u64::from(self.u32()) << 32 | u64::from(self.u32())),
        }
    }
    /// A communication step size: as [`Input::real`] but at most 10 s when positive, so
    /// that one execution stays short (the catalogue has the 1e6 s steps).
    pub fn step(&mut self) -> f64 {
        let h = self.real();
        if h > 10.0 { 10.0 } else { h }
    }
}
