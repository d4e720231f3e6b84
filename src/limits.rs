//! Every bound ikchain puts on what it is given, in one place. Inside them every number it
//! computes and prints stays finite; beyond them flags and files get an error that names the
//! flag or field (exit 2), and the library an [`Error`](crate::Error).

/// Largest magnitude of a coordinate (base, target, path point, centre, radius), a length and
/// a chain's reach, pixels. Beyond it squares and sums could overflow.
pub const MAX_COORD: f64 = 1e12;

/// Largest stretch factor (`--stretch`): a path at most a thousand times its rest length.
pub const MAX_STRETCH: f64 = 1000.0;

/// Most segments of a chain, from flags, files and the library alike (the window's `+` stops
/// earlier, at `app::MAX_LIVE_SEGMENTS`).
pub const MAX_SEGMENTS: usize = 100_000;

/// Largest magnitude of an angle given in radians that is reduced into one turn, in degrees;
/// beyond it the reduction of a radian value is meaningless in `f64`. (Degrees are reduced
/// exactly by the file and flag readers, so they may be larger there.)
pub const MAX_ANGLE_DEG: f64 = 1e9;

/// Smallest probe `g`, degrees: below it `err(a + g e_i) - err(a - g e_i)` drowns in the
/// rounding of `f64` and the gradient solver could not move.
pub const MIN_PROBE_DEG: f64 = 1e-6;

/// Most iterations one solve may be given: a solve always ends, even in the classic mode,
/// which can hover near a target without ever reaching the tolerance.
pub const MAX_ITERATIONS: usize = 1_000_000;

/// The genetic algorithm's population when none is given: poses per generation.
pub const DEFAULT_POPULATION: usize = 32;

/// Smallest population of the genetic algorithm: the current pose, one elite and two to breed.
pub const MIN_POPULATION: usize = 4;

/// Largest population of the genetic algorithm (each generation evaluates every pose).
pub const MAX_POPULATION: usize = 10_000;
/// Most numbers the genetic algorithm's population may hold: joints x population (8e8 bytes
/// for it and its next generation); a larger solve is refused up front, never an abort.
pub const MAX_GENETIC_NUMBERS: u64 = 100_000_000;

/// Largest weight of an effector (so weighted sums stay finite).
pub const MAX_WEIGHT: f64 = 1e12;

/// Largest width or height of a canvas, a window or an output frame, pixels (a 16384x16384
/// RGBA frame is 1 GiB).
pub const MAX_SIDE: u32 = 16_384;

/// Largest input file (chain file, script, targets CSV) that is read, bytes: 256 MiB.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// Most targets per set of `ikchain bench`.
pub const MAX_BENCH_TARGETS: usize = 1_000_000;

/// The largest rest weight (`--rest-weight`): beyond it every step takes the whole way anyway.
pub const MAX_REST_WEIGHT: f64 = 1e6;

/// The largest angle weight (`--angle-weight`), pixels per radian: beyond it a point goal's
/// error is lost in the rounding of the angle's, and no method reaches both.
pub const MAX_ANGLE_WEIGHT: f64 = 1e6;

/// Most seeded restarts of one solve (`--restarts`): each may take the whole iteration limit.
pub const MAX_RESTARTS: usize = 10_000;
