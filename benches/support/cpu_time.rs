//! A criterion measurement of CPU time (Linux `clock_gettime`), shared by the benches:
//! on this project's shared 2-core machines wall time mostly measures the neighbours.
//! `CpuTime::THREAD` counts the benchmark thread only; `CpuTime::PROCESS` also counts the
//! work the code hands to other threads (rayon).

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::Throughput;

pub struct CpuTime {
    clock: i32,
}

// Each bench includes this file as its own module and uses one of the two clocks.
#[allow(dead_code)]
impl CpuTime {
    pub const THREAD: CpuTime = CpuTime { clock: 3 };
    pub const PROCESS: CpuTime = CpuTime { clock: 2 };

    /// The clock's reading now, in nanoseconds (for timings printed outside criterion).
    pub fn now(&self) -> u64 {
        cpu_ns(self.clock)
    }
}

/// CPU time of `clock`, in nanoseconds.
#[cfg(target_os = "linux")]
fn cpu_ns(clock: i32) -> u64 {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    let mut ts = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    unsafe { clock_gettime(clock, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Elsewhere: wall time since the first call (CPU clocks are Linux-only here).
#[cfg(not(target_os = "linux"))]
fn cpu_ns(_clock: i32) -> u64 {
    use std::sync::OnceLock;
    static START: OnceLock<std::time::Instant> = OnceLock::new();
    START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_nanos() as u64
}

struct Nanos;

impl ValueFormatter for Nanos {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (div, unit) = if typical >= 1e6 {
            (1e6, "ms (cpu)")
        } else {
            (1e3, "µs (cpu)")
        };
        values.iter_mut().for_each(|v| *v /= div);
        unit
    }
    fn scale_throughputs(&self, _: f64, _: &Throughput, _: &mut [f64]) -> &'static str {
        "ns (cpu)"
    }
    fn scale_for_machines(&self, _: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        cpu_ns(self.clock)
    }
    fn end(&self, start: u64) -> u64 {
        cpu_ns(self.clock).saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &Nanos
    }
}
