//! The firmware's scenario on the build machine: the reference the QEMU runs must match.
use ce150_core::{ConfigError, I8F24};
use ce150_firmware::{controller, run};

fn main() -> Result<(), ConfigError> {
    let f = run(
        &controller::<f32>()?,
        |_, _, _| {},
        |c, s, y, r| c.step(s, y, r).u,
    )?;
    println!(
        "scalar=f32 checksum={:08x} final_error_urad={:.3},{:.3}",
        f.checksum,
        f.final_error[0] * 1e6,
        f.final_error[1] * 1e6
    );
    let x = run(
        &controller::<I8F24>()?,
        |_, _, _| {},
        |c, s, y, r| c.step(s, y, r).u,
    )?;
    println!(
        "scalar=I8F24 checksum={:08x} final_error_urad={:.3},{:.3}",
        x.checksum,
        x.final_error[0] * 1e6,
        x.final_error[1] * 1e6
    );
    Ok(())
}
