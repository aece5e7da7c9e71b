//! The firmware's scenario on the build machine: the reference the QEMU runs must match.
use ce150_core::{ConfigError, I8F24, Scalar};
use ce150_firmware::{Bits, F32, controller, run, run_faulty};

fn report<S: Scalar + Bits>(name: &str) -> Result<(), ConfigError> {
    let s = run(
        &controller::<S>()?,
        |_, _, _| {},
        |c, s, y, r| c.step(s, y, r).u,
    )?;
    let (faults, fe, rejected) = run_faulty(&controller::<S>()?)?;
    println!(
        "scalar={name} checksum={:08x} final_error_urad={:.3},{:.3} fault_run={faults:08x} fault_run_error_urad={:.3},{:.3} rejected={rejected} preset={}",
        s.checksum,
        s.final_error[0] * 1e6,
        s.final_error[1] * 1e6,
        fe[0] * 1e6,
        fe[1] * 1e6,
        ce150_firmware::PRESET.name()
    );
    Ok(())
}

fn main() -> Result<(), ConfigError> {
    report::<f32>("f32")?;
    report::<F32>("F32")?;
    report::<I8F24>("I8F24")
}
