//! What a run records: the [`Trace`] (one column per signal, one entry per controller sample)
//! and [`CHANNELS`], the one table that names every signal. The MCAP schemas, the arrays of
//! Python's `simulate`, the names `read_mcap` returns and the Python stubs all derive from it.

/// The axes, as every name in files, logs and APIs spells them (ψ and φ are the math's names).
pub const AXES: [&str; 2] = ["elevation", "azimuth"];

/// A signal's type in one sample, and its column in a [`Trace`].
pub trait Signal: Copy + Default {
    /// The column: a vector per value.
    type Column: Clone + std::fmt::Debug + Default + PartialEq;
    /// Appends `v` to `column`.
    fn push(column: &mut Self::Column, v: Self);
    /// Reserves room for `n` more samples.
    fn reserve(column: &mut Self::Column, n: usize);
    /// Entry `k` of `column`.
    fn at(column: &Self::Column, k: usize) -> Self;
}

macro_rules! scalar_signal {
    ($t:ty) => {
        impl Signal for $t {
            type Column = Vec<$t>;
            fn push(column: &mut Vec<$t>, v: $t) {
                column.push(v);
            }
            fn reserve(column: &mut Vec<$t>, n: usize) {
                column.reserve_exact(n);
            }
            fn at(column: &Vec<$t>, k: usize) -> $t {
                column[k]
            }
        }
        impl Signal for [$t; 2] {
            type Column = [Vec<$t>; 2];
            fn push(column: &mut [Vec<$t>; 2], v: [$t; 2]) {
                column[0].push(v[0]);
                column[1].push(v[1]);
            }
            fn reserve(column: &mut [Vec<$t>; 2], n: usize) {
                column[0].reserve_exact(n);
                column[1].reserve_exact(n);
            }
            fn at(column: &[Vec<$t>; 2], k: usize) -> [$t; 2] {
                [column[0][k], column[1][k]]
            }
        }
    };
}
scalar_signal!(f64);
scalar_signal!(bool);

/// The signals, listed once: they make both [`Sample`] (one controller sample, as the loop
/// produces it and a streamed log consumes it) and [`Trace`] (one column per signal).
macro_rules! signals {
    ($($(#[$doc:meta])* $field:ident: $ty:ty,)*) => {
        /// Every recorded signal at one controller sample.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct Sample {
            $($(#[$doc])* pub $field: $ty,)*
        }

        /// Every recorded signal, one entry per controller sample.
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct Trace {
            $($(#[$doc])* pub $field: <$ty as Signal>::Column,)*
        }

        impl Trace {
            /// Appends one sample.
            pub fn push(&mut self, s: &Sample) {
                $(<$ty as Signal>::push(&mut self.$field, s.$field);)*
            }

            /// Sample `k` (which must be below [`Trace::len`]).
            pub fn sample(&self, k: usize) -> Sample {
                Sample { $($field: <$ty as Signal>::at(&self.$field, k),)* }
            }

            /// An empty trace with room for `n` samples.
            pub fn with_capacity(n: usize) -> Self {
                let mut tr = Self::default();
                $(<$ty as Signal>::reserve(&mut tr.$field, n);)*
                tr
            }
        }
    };
}

signals! {
    /// Time at the sample, s.
    t: f64,
    /// True (ψ, φ), rad.
    q: [f64; 2],
    /// True (ψ̇, φ̇), rad/s.
    qd: [f64; 2],
    /// Rotor speeds (ω₁, ω₂), MU.
    w: [f64; 2],
    /// Propeller torques (τ₁(ω₁), τ₂(ω₂)) by the plant's law, N·m.
    torque: [f64; 2],
    /// Measured (ψ, φ), rad.
    measured: [f64; 2],
    /// Raw references, rad.
    r: [f64; 2],
    /// Smoothed references, rad.
    q_ref: [f64; 2],
    /// Commands (u₁, u₂), MU.
    u: [f64; 2],
    /// Command saturated.
    saturated: [bool; 2],
    /// Sliding variables σ, rad/s.
    sigma: [f64; 2],
    /// Disturbance estimates, rad/s².
    disturbance_estimate: [f64; 2],
    /// Velocity estimates, rad/s.
    velocity_estimate: [f64; 2],
    /// Disturbance applied to the plant, rad/s².
    disturbance: [f64; 2],
    /// Measurement rejected by the fault policy.
    fault: bool,
}

/// What a channel's samples are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Numbers (f64; JSON numbers in the log, `null` if not finite).
    Number,
    /// Flags (bool).
    Boolean,
}

/// A channel's samples, borrowed from a trace.
#[derive(Clone, Copy, Debug)]
pub enum Column<'a> {
    /// Numbers.
    Number(&'a [f64]),
    /// Flags.
    Boolean(&'a [bool]),
}

/// A channel's samples, mutably (to fill a trace from arrays).
#[derive(Debug)]
pub enum ColumnMut<'a> {
    /// Numbers.
    Number(&'a mut Vec<f64>),
    /// Flags.
    Boolean(&'a mut Vec<bool>),
}

/// One recorded signal.
#[derive(Clone, Copy, Debug)]
pub struct Channel {
    /// Name: the array's key in Python, the field in the log's topic.
    pub name: &'static str,
    /// MCAP topic the field is in; `None` for the time, which is the messages' log time.
    pub topic: Option<&'static str>,
    /// Unit.
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// Numbers or flags.
    pub kind: Kind,
    column: fn(&Trace) -> Column<'_>,
    column_mut: fn(&mut Trace) -> ColumnMut<'_>,
    sample: fn(&Sample) -> f64,
}

impl Channel {
    /// This channel's samples in `tr`.
    pub fn column<'a>(&self, tr: &'a Trace) -> Column<'a> {
        (self.column)(tr)
    }

    /// This channel's samples in `tr`, mutably.
    pub fn column_mut<'a>(&self, tr: &'a mut Trace) -> ColumnMut<'a> {
        (self.column_mut)(tr)
    }

    /// Its value in one sample, as a number (flags as 0 or 1).
    pub fn of(&self, s: &Sample) -> f64 {
        (self.sample)(s)
    }

    /// Sample `k` as a number (flags as 0 or 1).
    pub fn value(&self, tr: &Trace, k: usize) -> f64 {
        match self.column(tr) {
            Column::Number(v) => v[k],
            Column::Boolean(v) => f64::from(u8::from(v[k])),
        }
    }
}

macro_rules! channel {
    ($name:literal, $topic:expr, $unit:literal, $desc:literal, Number, $($path:tt)+) => {
        Channel {
            name: $name,
            topic: $topic,
            unit: $unit,
            description: $desc,
            kind: Kind::Number,
            column: |t| Column::Number(&t.$($path)+),
            column_mut: |t| ColumnMut::Number(&mut t.$($path)+),
            sample: |s| s.$($path)+,
        }
    };
    ($name:literal, $topic:expr, $unit:literal, $desc:literal, Boolean, $($path:tt)+) => {
        Channel {
            name: $name,
            topic: $topic,
            unit: $unit,
            description: $desc,
            kind: Kind::Boolean,
            column: |t| Column::Boolean(&t.$($path)+),
            column_mut: |t| ColumnMut::Boolean(&mut t.$($path)+),
            sample: |s| f64::from(u8::from(s.$($path)+)),
        }
    };
}

const STATE: Option<&str> = Some("/state");
const MEASUREMENT: Option<&str> = Some("/measurement");
const REFERENCE: Option<&str> = Some("/reference");
const COMMAND: Option<&str> = Some("/command");
const CONTROLLER: Option<&str> = Some("/controller");
const DISTURBANCE: Option<&str> = Some("/disturbance");

/// Every recorded signal, in the order of the log's topics and fields.
#[rustfmt::skip]
pub const CHANNELS: [Channel; 28] = [
    channel!("t", None, "s", "time of the sample (the log's message time)", Number, t),
    channel!("elevation", STATE, "rad", "elevation ψ", Number, q[0]),
    channel!("elevation_rate", STATE, "rad/s", "elevation rate ψ̇", Number, qd[0]),
    channel!("azimuth", STATE, "rad", "azimuth φ", Number, q[1]),
    channel!("azimuth_rate", STATE, "rad/s", "azimuth rate φ̇", Number, qd[1]),
    channel!("w1", STATE, "MU", "main rotor speed ω₁", Number, w[0]),
    channel!("w2", STATE, "MU", "tail rotor speed ω₂", Number, w[1]),
    channel!("elevation_measured", MEASUREMENT, "rad", "measured elevation", Number, measured[0]),
    channel!("azimuth_measured", MEASUREMENT, "rad", "measured azimuth", Number, measured[1]),
    channel!("elevation_reference", REFERENCE, "rad", "raw elevation reference", Number, r[0]),
    channel!("azimuth_reference", REFERENCE, "rad", "raw azimuth reference", Number, r[1]),
    channel!("elevation_reference_smoothed", REFERENCE, "rad", "smoothed elevation reference", Number, q_ref[0]),
    channel!("azimuth_reference_smoothed", REFERENCE, "rad", "smoothed azimuth reference", Number, q_ref[1]),
    channel!("u1", COMMAND, "MU", "main motor command", Number, u[0]),
    channel!("u2", COMMAND, "MU", "tail motor command", Number, u[1]),
    channel!("main_torque", COMMAND, "N·m", "main propeller torque at ω₁ (plant's law)", Number, torque[0]),
    channel!("tail_torque", COMMAND, "N·m", "tail propeller torque at ω₂ (plant's law)", Number, torque[1]),
    channel!("u1_saturated", COMMAND, "", "u1 limited", Boolean, saturated[0]),
    channel!("u2_saturated", COMMAND, "", "u2 limited", Boolean, saturated[1]),
    channel!("elevation_sigma", CONTROLLER, "rad/s", "elevation sliding variable σ", Number, sigma[0]),
    channel!("elevation_disturbance_estimate", CONTROLLER, "rad/s²", "elevation disturbance estimate τ̂_dis/a_N", Number, disturbance_estimate[0]),
    channel!("elevation_velocity_estimate", CONTROLLER, "rad/s", "elevation velocity the law used", Number, velocity_estimate[0]),
    channel!("azimuth_sigma", CONTROLLER, "rad/s", "azimuth sliding variable σ", Number, sigma[1]),
    channel!("azimuth_disturbance_estimate", CONTROLLER, "rad/s²", "azimuth disturbance estimate τ̂_dis/a_N", Number, disturbance_estimate[1]),
    channel!("azimuth_velocity_estimate", CONTROLLER, "rad/s", "azimuth velocity the law used", Number, velocity_estimate[1]),
    channel!("fault", CONTROLLER, "", "measurement rejected by the fault policy", Boolean, fault),
    channel!("elevation_disturbance", DISTURBANCE, "rad/s²", "disturbance applied to the elevation", Number, disturbance[0]),
    channel!("azimuth_disturbance", DISTURBANCE, "rad/s²", "disturbance applied to the azimuth", Number, disturbance[1]),
];

/// The channel named `name`.
pub fn channel(name: &str) -> Option<&'static Channel> {
    CHANNELS.iter().find(|c| c.name == name)
}

/// The log's topics in order, each with its channels.
pub fn topics() -> Vec<(&'static str, Vec<&'static Channel>)> {
    let mut out: Vec<(&'static str, Vec<&'static Channel>)> = Vec::new();
    for c in &CHANNELS {
        let Some(topic) = c.topic else { continue };
        match out.iter_mut().find(|(t, _)| *t == topic) {
            Some((_, v)) => v.push(c),
            None => out.push((topic, vec![c])),
        }
    }
    out
}

/// The channel table as docs/simulator.md shows it (Markdown, one row per channel).
pub fn markdown_table() -> String {
    let mut out =
        String::from("| name | unit | topic | description |\n| --- | --- | --- | --- |\n");
    for c in &CHANNELS {
        let unit = if c.kind == Kind::Boolean {
            "bool"
        } else {
            c.unit
        };
        let topic = c
            .topic
            .map_or("(log time)".to_string(), |t| format!("`{t}`"));
        out.push_str(&format!(
            "| `{}` | {unit} | {topic} | {} |\n",
            c.name, c.description
        ));
    }
    out
}

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The name of the first channel whose length differs from the time's, if any.
    pub fn ragged(&self) -> Option<&'static str> {
        let n = self.len();
        CHANNELS
            .iter()
            .find(|c| match c.column(self) {
                Column::Number(v) => v.len() != n,
                Column::Boolean(v) => v.len() != n,
            })
            .map(|c| c.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The docs' table is this table: regenerate it with
    /// `CE150_BLESS=1 cargo test -p ce150-sim --lib docs_channel_table`.
    #[test]
    fn docs_channel_table_is_the_source_table() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/simulator.md");
        let doc = std::fs::read_to_string(path).unwrap();
        let (begin, end) = ("<!-- channels:begin -->\n", "<!-- channels:end -->");
        let i = doc.find(begin).expect("begin marker") + begin.len();
        let j = doc.find(end).expect("end marker");
        if std::env::var_os("CE150_BLESS").is_some() {
            let new = format!("{}{}{}", &doc[..i], markdown_table(), &doc[j..]);
            std::fs::write(path, new).unwrap();
            return;
        }
        assert_eq!(
            &doc[i..j],
            markdown_table(),
            "docs/simulator.md's channel table differs from CHANNELS"
        );
    }

    #[test]
    fn names_are_unique_and_every_column_is_named_once() {
        let mut names: Vec<&str> = CHANNELS.iter().map(|c| c.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), CHANNELS.len());
        // Every column of a trace belongs to exactly one channel: fill each channel with its
        // own index and read them back.
        let mut tr = Trace::default();
        for (i, c) in CHANNELS.iter().enumerate() {
            match c.column_mut(&mut tr) {
                ColumnMut::Number(v) => v.push(i as f64),
                ColumnMut::Boolean(v) => v.push(i % 2 == 1),
            }
        }
        for (i, c) in CHANNELS.iter().enumerate() {
            match c.column(&tr) {
                Column::Number(v) => assert_eq!(v, [i as f64], "{}", c.name),
                Column::Boolean(v) => assert_eq!(v, [i % 2 == 1], "{}", c.name),
            }
        }
    }
}
