//! Process-wide allocator policy for freed memory.
//!
//! A 960×540 scene's feature fields are ~50 MB of `f32` arrays. By default glibc hands
//! blocks that large back to the kernel when they are freed, so the next scene's fields
//! land on fresh pages, and the kernel's page faults and zeroing cost about as much as
//! computing the fields (measured in `benches/features.rs`). A process that handles one
//! scene after another (the REPL, a perception loop) does better by keeping freed memory
//! for reuse; its footprint then stays at its peak instead of shrinking between scenes.

/// What happens to large blocks when they are freed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreedMemory {
    /// Kept by the allocator and reused by later allocations (what the binary does).
    KeepForReuse,
    /// Every block of 256 KiB or more is mapped on its own and unmapped when freed, so
    /// each allocation starts on fresh pages: the first scene of a process, every time.
    ReturnToKernel,
}

/// Sets the policy for the whole process; `false` when the platform's allocator has no
/// such setting (anything but glibc), in which case nothing changes.
pub fn set_freed_memory(policy: FreedMemory) -> bool {
    imp::set(policy)
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
mod imp {
    use super::FreedMemory;

    pub fn set(policy: FreedMemory) -> bool {
        let (mmap_threshold, trim_threshold) = match policy {
            // glibc's largest mmap threshold; keep up to 1 GiB free at the top of the heap.
            FreedMemory::KeepForReuse => (32 << 20, 1 << 30),
            FreedMemory::ReturnToKernel => (256 << 10, 128 << 10),
        };
        // SAFETY: `mallopt` only changes allocator parameters; it is safe to call at any
        // time from any thread.
        unsafe {
            libc::mallopt(libc::M_MMAP_THRESHOLD, mmap_threshold) == 1
                && libc::mallopt(libc::M_TRIM_THRESHOLD, trim_threshold) == 1
        }
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
mod imp {
    use super::FreedMemory;

    pub fn set(_policy: FreedMemory) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_policies_are_accepted_by_glibc() {
        let expected = cfg!(all(target_os = "linux", target_env = "gnu"));
        assert_eq!(set_freed_memory(FreedMemory::ReturnToKernel), expected);
        assert_eq!(set_freed_memory(FreedMemory::KeepForReuse), expected);
    }
}
