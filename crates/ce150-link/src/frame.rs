//! The frames and their fixed layouts.

/// Which number type the controller computes in, so the host knows what the raw words mean.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalarKind {
    /// IEEE 754 single precision: a word is `f32::to_bits`.
    F32,
    /// Fixed point with 24 fractional bits: a word is the `i32` raw value, as `u32`.
    I8F24,
}

impl ScalarKind {
    /// Every kind, in the order of its wire code.
    pub const ALL: [ScalarKind; 2] = [ScalarKind::F32, ScalarKind::I8F24];

    /// The wire code.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The kind with wire code `c`.
    pub fn from_code(c: u8) -> Option<Self> {
        Self::ALL.get(usize::from(c)).copied()
    }

    /// The name used on the command line and in logs.
    pub const fn name(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::I8F24 => "I8F24",
        }
    }
}

/// Target → host, the answer to [`Frame::Hello`] and to [`Frame::Start`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ready {
    /// The controller's number type.
    pub scalar: ScalarKind,
    /// 0: ready (after a Start: the controller is built and initialised); otherwise the reason
    /// it is not ([`Ready::REJECTED`], [`Ready::NOT_STARTED`]).
    pub status: u8,
    /// The target's core clock, Hz, the unit of [`Command::cycles`] (0: not counted).
    pub clock_hz: u32,
}

impl Ready {
    /// Status: ready.
    pub const OK: u8 = 0;
    /// Status: the Start frame's configuration was rejected (preset or sample time).
    pub const REJECTED: u8 = 1;
    /// Status: no controller yet (the answer to a Hello).
    pub const NOT_STARTED: u8 = 2;
}

/// Host → target: build the controller and start it bumpless.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Start {
    /// The preset, as its index in the core's `Preset::ALL`.
    pub preset: u8,
    /// Sample time, µs.
    pub dt_us: u32,
    /// The deadline watchdog, µs of target time: a sample without a measurement frame by then
    /// is stepped as missing. 0: none (lockstep, the host sets the pace).
    pub timeout_us: u32,
    /// Measured (elevation, azimuth) at the start, raw scalar words (rad).
    pub q: [u32; 2],
    /// Motor commands at the start, raw scalar words (MU).
    pub u: [u32; 2],
}

/// Host → target: one sample's measurement; the target answers with one [`Command`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Measurement {
    /// The sample's number, from 0; the target steps once for every number it did not get.
    pub seq: u32,
    /// Measured (elevation, azimuth), raw scalar words, rad.
    pub q: [u32; 2],
    /// References (elevation, azimuth), raw scalar words, rad.
    pub r: [u32; 2],
    /// Validity bits: [`Measurement::Q_OK`], [`Measurement::R_OK`].
    pub flags: u8,
}

impl Measurement {
    /// Bits: the measurement of the elevation and of the azimuth is valid (finite, the
    /// encoder's status good).
    pub const Q_OK: [u8; 2] = [1, 2];
    /// Bits: the reference of the elevation and of the azimuth is valid.
    pub const R_OK: [u8; 2] = [4, 8];
    /// Every validity bit.
    pub const ALL_OK: u8 = 15;
}

/// Target → host: the commands of one sample, with telemetry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Command {
    /// The measurement's [`Measurement::seq`] this answers.
    pub seq: u32,
    /// Motor commands (u₁, u₂), raw scalar words, MU.
    pub u: [u32; 2],
    /// Sliding variables σ (elevation, azimuth), raw scalar words, rad/s.
    pub sigma: [u32; 2],
    /// Disturbance estimates (elevation, azimuth), raw scalar words, rad/s².
    pub disturbance: [u32; 2],
    /// Bits: [`Command::FAULT`], [`Command::REJECTED`], [`Command::MODE_SHIFT`] (2 bits of the
    /// fault mode), [`Command::SATURATED`], [`Command::CAUGHT_UP`], [`Command::DEADLINE`].
    pub flags: u16,
    /// Core clock cycles of the step (target time, [`Ready::clock_hz`]); 0 where not counted.
    pub cycles: u32,
}

impl Command {
    /// Bit: the measurement was rejected on some axis.
    pub const FAULT: u16 = 1;
    /// Bits: the elevation's, the azimuth's measurement was rejected.
    pub const REJECTED: [u16; 2] = [2, 4];
    /// Shift of the 2-bit fault mode: 0 tracking, 1 bridging, 2 cut, 3 foreign state.
    pub const MODE_SHIFT: u32 = 3;
    /// Bits: the elevation's, the azimuth's law saturated.
    pub const SATURATED: [u16; 2] = [32, 64];
    /// Bit: samples before this one were missing and were stepped as such first.
    pub const CAUGHT_UP: u16 = 128;
    /// Bit: a step took longer than the sample time (deadline miss).
    pub const DEADLINE: u16 = 256;

    /// The fault mode's code (0 tracking, 1 bridging, 2 cut, 3 foreign state).
    pub const fn mode(&self) -> u8 {
        ((self.flags >> Self::MODE_SHIFT) & 3) as u8
    }
}

/// Target → host, the answer to [`Frame::Stop`]: the target's counters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Status {
    /// The counters, in the order of [`crate::Counter::ALL`].
    pub counters: crate::Counters,
}

/// One frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// Host → target: announce yourself ([`Frame::Ready`]).
    Hello,
    /// Target → host.
    Ready(Ready),
    /// Host → target.
    Start(Start),
    /// Host → target.
    Measurement(Measurement),
    /// Target → host.
    Command(Command),
    /// Host → target: the run is over, report the counters ([`Frame::Status`]).
    Stop,
    /// Target → host.
    Status(Status),
}

/// A frame's kind: its wire code and payload length, defined once here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// [`Frame::Hello`].
    Hello,
    /// [`Frame::Ready`].
    Ready,
    /// [`Frame::Start`].
    Start,
    /// [`Frame::Measurement`].
    Measurement,
    /// [`Frame::Command`].
    Command,
    /// [`Frame::Stop`].
    Stop,
    /// [`Frame::Status`].
    Status,
}

impl Kind {
    /// Every kind, in the order of its wire code.
    pub const ALL: [Kind; 7] = [
        Kind::Hello,
        Kind::Ready,
        Kind::Start,
        Kind::Measurement,
        Kind::Command,
        Kind::Stop,
        Kind::Status,
    ];

    /// The wire code (the frame's second byte).
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The kind with wire code `c`.
    pub fn from_code(c: u8) -> Option<Self> {
        Self::ALL.get(usize::from(c)).copied()
    }

    /// The payload's length, bytes.
    pub const fn payload_len(self) -> usize {
        match self {
            Kind::Hello | Kind::Stop => 0,
            Kind::Ready => 6,
            Kind::Start => 25,
            Kind::Measurement => 21,
            Kind::Command => 34,
            Kind::Status => 4 * crate::Counter::ALL.len(),
        }
    }

    /// The name, for messages.
    pub const fn name(self) -> &'static str {
        match self {
            Kind::Hello => "hello",
            Kind::Ready => "ready",
            Kind::Start => "start",
            Kind::Measurement => "measurement",
            Kind::Command => "command",
            Kind::Stop => "stop",
            Kind::Status => "status",
        }
    }
}

impl Frame {
    /// The frame's kind.
    pub const fn kind(&self) -> Kind {
        match self {
            Frame::Hello => Kind::Hello,
            Frame::Ready(_) => Kind::Ready,
            Frame::Start(_) => Kind::Start,
            Frame::Measurement(_) => Kind::Measurement,
            Frame::Command(_) => Kind::Command,
            Frame::Stop => Kind::Stop,
            Frame::Status(_) => Kind::Status,
        }
    }

    /// Writes the payload into `out` (exactly `self.kind().payload_len()` bytes long).
    pub(crate) fn write_payload(&self, out: &mut [u8]) {
        let mut w = Writer { out, at: 0 };
        match self {
            Frame::Hello | Frame::Stop => {}
            Frame::Ready(r) => {
                w.u8(r.scalar.code());
                w.u8(r.status);
                w.u32(r.clock_hz);
            }
            Frame::Start(s) => {
                w.u8(s.preset);
                w.u32(s.dt_us);
                w.u32(s.timeout_us);
                w.words(s.q);
                w.words(s.u);
            }
            Frame::Measurement(m) => {
                w.u32(m.seq);
                w.words(m.q);
                w.words(m.r);
                w.u8(m.flags);
            }
            Frame::Command(c) => {
                w.u32(c.seq);
                w.words(c.u);
                w.words(c.sigma);
                w.words(c.disturbance);
                w.u16(c.flags);
                w.u32(c.cycles);
            }
            Frame::Status(s) => {
                for v in s.counters.values() {
                    w.u32(v);
                }
            }
        }
    }

    /// Reads a payload of kind `kind` (its length checked by the caller); `None` if a field
    /// holds a value its type does not have.
    pub(crate) fn read_payload(kind: Kind, p: &[u8]) -> Option<Frame> {
        let mut r = Reader { p, at: 0 };
        Some(match kind {
            Kind::Hello => Frame::Hello,
            Kind::Stop => Frame::Stop,
            Kind::Ready => Frame::Ready(Ready {
                scalar: ScalarKind::from_code(r.u8())?,
                status: r.u8(),
                clock_hz: r.u32(),
            }),
            Kind::Start => Frame::Start(Start {
                preset: r.u8(),
                dt_us: r.u32(),
                timeout_us: r.u32(),
                q: r.words(),
                u: r.words(),
            }),
            Kind::Measurement => Frame::Measurement(Measurement {
                seq: r.u32(),
                q: r.words(),
                r: r.words(),
                flags: r.u8(),
            }),
            Kind::Command => Frame::Command(Command {
                seq: r.u32(),
                u: r.words(),
                sigma: r.words(),
                disturbance: r.words(),
                flags: r.u16(),
                cycles: r.u32(),
            }),
            Kind::Status => {
                let mut c = crate::Counters::default();
                for k in crate::Counter::ALL {
                    c.set(k, r.u32());
                }
                Frame::Status(Status { counters: c })
            }
        })
    }
}

/// Little-endian fields into a buffer; past its end, writes are dropped (the caller sizes it).
struct Writer<'a> {
    out: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    #[inline(always)]
    fn bytes<const N: usize>(&mut self, b: [u8; N]) {
        if let Some(dst) = self.out.get_mut(self.at..self.at + N) {
            dst.copy_from_slice(&b);
        }
        self.at += N;
    }
    #[inline(always)]
    fn u8(&mut self, v: u8) {
        self.bytes([v]);
    }
    #[inline(always)]
    fn u16(&mut self, v: u16) {
        self.bytes(v.to_le_bytes());
    }
    #[inline(always)]
    fn u32(&mut self, v: u32) {
        self.bytes(v.to_le_bytes());
    }
    #[inline(always)]
    fn words(&mut self, v: [u32; 2]) {
        self.u32(v[0]);
        self.u32(v[1]);
    }
}

/// Little-endian fields from a buffer; past its end, zeros (the caller checks the length).
struct Reader<'a> {
    p: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    #[inline(always)]
    fn bytes<const N: usize>(&mut self) -> [u8; N] {
        let mut b = [0u8; N];
        if let Some(src) = self.p.get(self.at..self.at + N) {
            b.copy_from_slice(src);
        }
        self.at += N;
        b
    }
    #[inline(always)]
    fn u8(&mut self) -> u8 {
        self.bytes::<1>()[0]
    }
    #[inline(always)]
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.bytes())
    }
    #[inline(always)]
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.bytes())
    }
    #[inline(always)]
    fn words(&mut self) -> [u32; 2] {
        [self.u32(), self.u32()]
    }
}
