//! The FMU library carried inside a program or extension that packs FMUs: the `furuta` program
//! and the Python package's extension expand [`embedded_fmu_library!`](crate::embedded_fmu_library)
//! into an `embedded()` of their own, and their build scripts include `fmu/pack/embedded_build.rs`
//! (which tells them where cargo writes `libfuruta_fmu.so` in the same build).

/// Defines `fn embedded() -> Option<&'static [u8]>` in the crate that expands it: the bytes of
/// the FMU library that its build script found (cfg `furuta_embedded_fmu`, path in the env
/// `FURUTA_EMBEDDED_FMU`), taken in whole by the assembler's `.incbin` between two symbols of
/// that crate only, or `None` when the build carries none. The assembler reads the file when
/// code is generated, after cargo has linked the library; `cargo check` never reads it.
#[macro_export]
macro_rules! embedded_fmu_library {
    () => {
        #[cfg(furuta_embedded_fmu)]
        std::arch::global_asm!(
            ".pushsection .rodata.furuta_embedded_fmu,\"a\"",
            ".balign 16",
            ".globl furuta_embedded_fmu_start",
            ".hidden furuta_embedded_fmu_start",
            "furuta_embedded_fmu_start:",
            concat!(".incbin \"", env!("FURUTA_EMBEDDED_FMU"), "\""),
            ".globl furuta_embedded_fmu_end",
            ".hidden furuta_embedded_fmu_end",
            "furuta_embedded_fmu_end:",
            ".popsection",
        );

        #[cfg(furuta_embedded_fmu)]
        unsafe extern "C" {
            /// First byte of the embedded library.
            static furuta_embedded_fmu_start: u8;
            /// One past its last byte.
            static furuta_embedded_fmu_end: u8;
        }

        /// The FMU library built into this binary, if the build found where cargo writes it.
        #[cfg(furuta_embedded_fmu)]
        fn embedded() -> Option<&'static [u8]> {
            // SAFETY: the two symbols bound the bytes the assembler put in the read-only section
            // above, which live as long as the binary is loaded and are never written.
            let bytes = unsafe {
                let start = &raw const furuta_embedded_fmu_start;
                let end = &raw const furuta_embedded_fmu_end;
                std::slice::from_raw_parts(start, end as usize - start as usize)
            };
            // An empty file (never a library) counts as none.
            (!bytes.is_empty()).then_some(bytes)
        }

        /// The FMU library built into this binary: none in this build.
        #[cfg(not(furuta_embedded_fmu))]
        fn embedded() -> Option<&'static [u8]> {
            None
        }
    };
}
