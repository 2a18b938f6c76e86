//! Argument types parsed by clap value parsers, so that no raw string such as
//! `"640x480"` travels into the library.

use anyhow::{anyhow, bail, Result};
use grasplab::render::Backend;

/// Parses a comma-separated list of finite numbers.
fn floats(s: &str) -> Result<Vec<f64>> {
    s.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| anyhow!("{t:?} is not a finite number"))
        })
        .collect()
}

/// `WIDTHxHEIGHT`, each side 16..=8192 pixels.
pub fn size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once('x')
        .ok_or_else(|| anyhow!("expected WIDTHxHEIGHT"))?;
    let side = |v: &str| {
        v.parse::<u32>()
            .ok()
            .filter(|x| (16..=8192).contains(x))
            .ok_or_else(|| anyhow!("sides must be 16..=8192 pixels"))
    };
    Ok((side(w)?, side(h)?))
}

/// `x,y,z,roll,pitch,yaw` (length units, radians).
pub fn pose6(s: &str) -> Result<[f64; 6]> {
    floats(s)?
        .try_into()
        .map_err(|_| anyhow!("expected 6 numbers x,y,z,roll,pitch,yaw"))
}

/// `x,y,z` (a direction).
pub fn vec3(s: &str) -> Result<[f64; 3]> {
    floats(s)?
        .try_into()
        .map_err(|_| anyhow!("expected 3 numbers x,y,z"))
}

/// `finger=v1,v2,..`.
pub fn joints(s: &str) -> Result<(String, Vec<f64>)> {
    let Some((name, vals)) = s.split_once('=') else {
        bail!("expected finger=v1,v2,..");
    };
    Ok((name.to_string(), floats(vals)?))
}

/// `auto`, `vulkan` or `gl`.
pub fn backend(s: &str) -> Result<Backend> {
    Backend::parse(s).ok_or_else(|| anyhow!("unknown backend {s:?} (expected auto, vulkan or gl)"))
}

/// `degree` or `radian` (`--mjcf-angle`).
pub fn angle_unit(s: &str) -> Result<grasplab::model::AngleUnit> {
    grasplab::model::AngleUnit::parse(s)
        .ok_or_else(|| anyhow!("unknown angle unit {s:?} (expected degree or radian)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_parsers_accept_and_refuse() {
        assert_eq!(size("640x480").unwrap(), (640, 480));
        assert!(size("640").is_err() && size("8x8").is_err() && size("9000x10").is_err());
        assert_eq!(pose6("1,2,3,0,0,-1").unwrap()[5], -1.0);
        assert!(pose6("1,2").is_err() && pose6("1,2,3,4,5,nan").is_err());
        assert_eq!(
            joints("thumb=0.1,0.2").unwrap(),
            ("thumb".into(), vec![0.1, 0.2])
        );
        assert!(joints("thumb").is_err());
        assert_eq!(backend("GL").unwrap(), Backend::Gl);
        assert!(backend("metal").is_err());
    }
}
