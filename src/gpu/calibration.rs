//! The GPU's timestamps on the CPU's clock: VK_KHR_calibrated_timestamps (or its EXT
//! form) samples the device's timestamp counter and CLOCK_MONOTONIC (or
//! CLOCK_MONOTONIC_RAW) together, and a `Calibration` maps any later timestamp tick to
//! CLOCK_MONOTONIC nanoseconds with the timestamp period. The trace (src/gpu/trace.rs) puts
//! the GPU's passes beside the CPU's spans with it.

use crate::error::{Result, VkResultExt};
use ash::vk;

/// CLOCK_MONOTONIC now, in nanoseconds: the CPU clock of the trace and of every
/// `Calibration` (std's `Instant` reads the same clock on Linux).
pub fn cpu_now_ns() -> u64 {
    clock_ns(libc::CLOCK_MONOTONIC)
}

fn clock_ns(clock: libc::clockid_t) -> u64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `t` is a valid timespec to write into; both clocks exist on Linux.
    unsafe { libc::clock_gettime(clock, &mut t) };
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}

/// One calibration pair: a device timestamp and the CPU time (CLOCK_MONOTONIC) at which
/// it was taken, and how to step from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// The device's timestamp counter (in ticks, the valid bits only).
    pub device_tick: u64,
    /// CLOCK_MONOTONIC nanoseconds at `device_tick`.
    pub cpu_ns: u64,
    /// Nanoseconds per tick (VkPhysicalDeviceLimits::timestampPeriod).
    pub ns_per_tick: f64,
    /// Bits of a timestamp that are valid: ticks wrap at 2^bits.
    pub valid_bits: u32,
    /// The largest error of the pair that the driver states (vkGetCalibratedTimestamps's
    /// maxDeviation), nanoseconds; None when the pair was assumed, not sampled.
    pub max_deviation_ns: Option<u64>,
}

impl Calibration {
    /// A pair not sampled but assumed (no calibrated timestamps): the device's `tick` taken
    /// to be at CPU time `cpu_ns`.
    pub fn assumed(tick: u64, cpu_ns: u64, ns_per_tick: f64, valid_bits: u32) -> Calibration {
        Calibration { device_tick: tick, cpu_ns, ns_per_tick, valid_bits, max_deviation_ns: None }
    }

    /// The CPU time (CLOCK_MONOTONIC nanoseconds) of the device's timestamp `tick`: the
    /// ticks from the pair's (signed, within the valid bits, so a counter that wrapped
    /// between them still maps), times the period.
    pub fn to_cpu_ns(&self, tick: u64) -> f64 {
        let bits = self.valid_bits.clamp(1, 64);
        let mask = if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 };
        let up = (tick & mask).wrapping_sub(self.device_tick & mask) & mask;
        // Within half the counter's range ahead: after the pair; else before it.
        let ticks =
            if bits < 64 && up >= 1u64 << (bits - 1) { up as f64 - (mask as f64 + 1.0) } else { up as i64 as f64 };
        self.cpu_ns as f64 + ticks * self.ns_per_tick
    }
}

/// The calibrated-timestamps functions of a device that offers them, and the CPU time
/// domain they pair the device's with.
pub struct CalibratedTimestamps {
    functions: Functions,
    /// CLOCK_MONOTONIC, or CLOCK_MONOTONIC_RAW when the device has only that.
    pub host_domain: vk::TimeDomainKHR,
    /// The extension enabled: VK_KHR_calibrated_timestamps or VK_EXT_calibrated_timestamps.
    pub extension: &'static str,
}

enum Functions {
    Khr(ash::khr::calibrated_timestamps::Device),
    Ext(ash::ext::calibrated_timestamps::Device),
}

/// Which calibrated-timestamps extension a device offers (the KHR one first) and the CPU
/// time domain to pair with its DEVICE domain; None when it offers neither, or no DEVICE
/// and CLOCK_MONOTONIC(_RAW) pair. Called before the device is made: its name is the one
/// to enable.
pub(crate) fn choose(
    entry: &ash::Entry,
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
) -> Option<(&'static std::ffi::CStr, vk::TimeDomainKHR)> {
    let exts = unsafe { instance.enumerate_device_extension_properties(physical) }.ok()?;
    let has = |name: &std::ffi::CStr| exts.iter().any(|e| e.extension_name_as_c_str() == Ok(name));
    let (name, domains) = if has(ash::khr::calibrated_timestamps::NAME) {
        let loader = ash::khr::calibrated_timestamps::Instance::new(entry, instance);
        (ash::khr::calibrated_timestamps::NAME, unsafe {
            loader.get_physical_device_calibrateable_time_domains(physical)
        })
    } else if has(ash::ext::calibrated_timestamps::NAME) {
        let loader = ash::ext::calibrated_timestamps::Instance::new(entry, instance);
        (ash::ext::calibrated_timestamps::NAME, unsafe {
            loader.get_physical_device_calibrateable_time_domains(physical)
        })
    } else {
        return None;
    };
    let domains = domains.ok()?;
    if !domains.contains(&vk::TimeDomainKHR::DEVICE) {
        return None;
    }
    [vk::TimeDomainKHR::CLOCK_MONOTONIC, vk::TimeDomainKHR::CLOCK_MONOTONIC_RAW]
        .into_iter()
        .find(|d| domains.contains(d))
        .map(|d| (name, d))
}

impl CalibratedTimestamps {
    /// The functions of `name` (as `choose` gave it) on `device`, made with it enabled.
    pub(crate) fn new(
        instance: &ash::Instance,
        device: &ash::Device,
        name: &'static std::ffi::CStr,
        host_domain: vk::TimeDomainKHR,
    ) -> CalibratedTimestamps {
        let (functions, extension) = if name == ash::khr::calibrated_timestamps::NAME {
            (
                Functions::Khr(ash::khr::calibrated_timestamps::Device::new(instance, device)),
                "VK_KHR_calibrated_timestamps",
            )
        } else {
            (
                Functions::Ext(ash::ext::calibrated_timestamps::Device::new(instance, device)),
                "VK_EXT_calibrated_timestamps",
            )
        };
        CalibratedTimestamps { functions, host_domain, extension }
    }

    /// The host domain's name, for the trace's metadata.
    pub fn host_domain_name(&self) -> &'static str {
        match self.host_domain {
            vk::TimeDomainKHR::CLOCK_MONOTONIC_RAW => "CLOCK_MONOTONIC_RAW",
            _ => "CLOCK_MONOTONIC",
        }
    }
}

impl CalibratedTimestamps {
    /// A calibration pair taken now (`Gpu::calibrate` calls this with its device's
    /// timestamp period and valid bits). A CLOCK_MONOTONIC_RAW pair is moved to
    /// CLOCK_MONOTONIC by reading both clocks around it (the difference is the time the
    /// kernel has slewed the clock by; the half-gap between the two reads is added to the
    /// stated deviation).
    pub fn calibrate(&self, timestamp_period: f32, valid_bits: u32) -> Result<Calibration> {
        let calibrated = self;
        let info = [
            vk::CalibratedTimestampInfoKHR::default().time_domain(vk::TimeDomainKHR::DEVICE),
            vk::CalibratedTimestampInfoKHR::default().time_domain(calibrated.host_domain),
        ];
        let (stamps, deviation) = unsafe {
            match &calibrated.functions {
                Functions::Khr(f) => f.get_calibrated_timestamps(&info),
                Functions::Ext(f) => f.get_calibrated_timestamps(&info),
            }
        }
        .vk("vkGetCalibratedTimestamps")?;
        let (mut cpu_ns, mut deviation) = (stamps[1], deviation);
        if calibrated.host_domain == vk::TimeDomainKHR::CLOCK_MONOTONIC_RAW {
            let before = cpu_now_ns();
            let raw = clock_ns(libc::CLOCK_MONOTONIC_RAW);
            let after = cpu_now_ns();
            let monotonic = before + (after - before) / 2;
            cpu_ns = (cpu_ns as i128 + monotonic as i128 - raw as i128) as u64;
            deviation += (after - before).div_ceil(2);
        }
        let mask = if valid_bits >= 64 { u64::MAX } else { (1u64 << valid_bits) - 1 };
        Ok(Calibration {
            device_tick: stamps[0] & mask,
            cpu_ns,
            ns_per_tick: timestamp_period as f64,
            valid_bits,
            max_deviation_ns: Some(deviation),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Catches: the period not applied (tried: 400 ticks read 400 ns, not 1 000), the pair's
    // CPU time left out (tried: the pair itself at 0), the pair ignored and ticks taken as
    // nanoseconds (tried: 2 500), and a counter that wrapped mapped 2^32 ticks away.
    #[test]
    fn ticks_map_through_the_pair_and_the_period_and_wrap() {
        let c = Calibration {
            device_tick: 1000,
            cpu_ns: 5_000_000,
            ns_per_tick: 2.5,
            valid_bits: 64,
            max_deviation_ns: Some(1),
        };
        assert_eq!(c.to_cpu_ns(1000), 5_000_000.0, "the pair itself");
        assert_eq!(c.to_cpu_ns(1400), 5_001_000.0, "400 ticks of 2.5 ns after it");
        assert_eq!(c.to_cpu_ns(600), 4_999_000.0, "and before it");
        // A 32-bit counter that wrapped between the pair and the timestamp.
        let w = Calibration {
            device_tick: u32::MAX as u64 - 9,
            cpu_ns: 1_000,
            ns_per_tick: 1.0,
            valid_bits: 32,
            max_deviation_ns: None,
        };
        assert_eq!(w.to_cpu_ns(10), 1_020.0, "20 ticks on, across the wrap");
        assert_eq!(w.to_cpu_ns(u32::MAX as u64 - 19), 990.0, "10 ticks before");
        let a = Calibration::assumed(50, 700, 1.0, 64);
        assert_eq!((a.to_cpu_ns(40), a.max_deviation_ns), (690.0, None));
    }
}
