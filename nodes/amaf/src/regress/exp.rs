//! An inlinable exp(x) for the radial basis kernels, bit-identical to the C library's.
//!
//! The kernel exp(-|z - c|^2 / 2w^2) is most of AMAF's CPU time (the ERROR MINIMIZER's
//! rollouts and the model fits). glibc >= 2.28 (and musl >= 1.1.20) compute exp with the
//! algorithm of ARM's optimized-routines (MIT licence): exp(x) = 2^(k/N) exp(r), N = 128,
//! with a 2N-entry table and a degree-5 polynomial. On x86-64 glibc runs a build of it with
//! fused multiply-adds when the CPU has FMA and AVX2 (`__exp_fma`). [`exp_fma`] is that
//! build's fast path, operation for operation (each fused multiply-add where the library's
//! machine code has one: checked against the disassembly of glibc 2.36's `__ieee754_exp_fma`
//! and by the unit test below, which compares it with `f64::exp` bit for bit); inputs
//! outside the fast path (|x| < 2^-54, |x| >= 512, non-finite) go to `f64::exp`. Inlined
//! into the kernel loops it saves the call through the PLT and the errno wrapper and lets
//! the loop overlap consecutive evaluations.
//!
//! Used only where [`available`] says the library would take the same path (x86-64, FMA
//! and AVX2, the GNU C library); elsewhere the callers use `f64::exp`.

/// Whether [`exp_fma`] gives exactly what `f64::exp` gives on this machine: x86-64 with
/// FMA and AVX2 (glibc's condition for its FMA build of exp) and the GNU C library.
#[inline]
pub(crate) fn available() -> bool {
    #[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
    {
        std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu")))]
    {
        false
    }
}

/// Whether the CPU also has AVX-512F (the kernels' eight-lane paths; same results).
#[inline]
pub(crate) fn avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

pub(super) const INV_LN2_N: f64 = f64::from_bits(0x4067_1547_652b_82fe); // N / ln 2
pub(super) const NEG_LN2_HI_N: f64 = f64::from_bits(0xbf76_2e42_fefa_0000); // -ln 2 / N, high part
pub(super) const NEG_LN2_LO_N: f64 = f64::from_bits(0xbd0c_f79a_bc9e_3b3a); // -ln 2 / N, low part
pub(super) const C2: f64 = f64::from_bits(0x3fdf_ffff_ffff_fdbd);
pub(super) const C3: f64 = f64::from_bits(0x3fc5_5555_5555_543c);
pub(super) const C4: f64 = f64::from_bits(0x3fa5_5555_cf17_2b91);
pub(super) const C5: f64 = f64::from_bits(0x3f81_1111_67a4_d017);
pub(super) const SHIFT: f64 = f64::from_bits(0x4338_0000_0000_0000); // 1.5 * 2^52
pub(super) const TABLE_BITS: u32 = 7;
/// Mask of k mod N.
pub(super) const N_MASK: i64 = (1 << TABLE_BITS) - 1;
/// The fast path is 2^-54 <= |x| < 512.
pub(super) const FAST_MIN: f64 = f64::from_bits(0x3c90_0000_0000_0000);
/// See [`FAST_MIN`].
pub(super) const FAST_MAX: f64 = 512.0;

/// exp(x) by the FMA build's fast path; other inputs by `f64::exp`. Exact only with
/// hardware FMA: call it from code compiled with the `fma` target feature (else
/// `mul_add` is a library call: correct, but slow).
#[inline(always)]
pub(crate) fn exp_fma(x: f64) -> f64 {
    let abstop = ((x.to_bits() >> 52) & 0x7ff) as u32;
    // fast path: 2^-54 <= |x| < 512 (glibc: `abstop - top12(0x1p-54) < top12(512) - top12(0x1p-54)`)
    if abstop.wrapping_sub(0x3c9) >= 0x3f {
        return x.exp();
    }
    // x = k ln2/N + r, |r| <= ln2/2N; kd = k + SHIFT in one fused operation
    let kd = x.mul_add(INV_LN2_N, SHIFT);
    let ki = kd.to_bits();
    let kd = kd - SHIFT;
    let r = kd.mul_add(NEG_LN2_HI_N, x);
    let r = kd.mul_add(NEG_LN2_LO_N, r);
    // 2^(k/N) ~= scale * (1 + tail)
    let idx = 2 * (ki & N_MASK as u64) as usize;
    let top = ki << (52 - TABLE_BITS);
    let tail = f64::from_bits(TABLE[idx]);
    let scale = f64::from_bits(TABLE[idx + 1].wrapping_add(top));
    let r2 = r * r;
    let p23 = r.mul_add(C3, C2);
    let p45 = r.mul_add(C5, C4);
    let tmp = p23.mul_add(r2, tail + r);
    let tmp = (r2 * r2).mul_add(p45, tmp);
    scale.mul_add(tmp, scale)
}

/// 2^(i/N) for i < N: `TABLE[2i + 1]` is its bits minus `i << 45`, `TABLE[2i]` the
/// bits of its rounding error relative to it (optimized-routines' `__exp_data.tab`).
#[rustfmt::skip]
pub(super) static TABLE: [u64; 2 << TABLE_BITS] = [
    0x0000000000000000, 0x3ff0000000000000, 0x3c9b3b4f1a88bf6e, 0x3feff63da9fb3335,
    0xbc7160139cd8dc5d, 0x3fefec9a3e778061, 0xbc905e7a108766d1, 0x3fefe315e86e7f85,
    0x3c8cd2523567f613, 0x3fefd9b0d3158574, 0xbc8bce8023f98efa, 0x3fefd06b29ddf6de,
    0x3c60f74e61e6c861, 0x3fefc74518759bc8, 0x3c90a3e45b33d399, 0x3fefbe3ecac6f383,
    0x3c979aa65d837b6d, 0x3fefb5586cf9890f, 0x3c8eb51a92fdeffc, 0x3fefac922b7247f7,
    0x3c3ebe3d702f9cd1, 0x3fefa3ec32d3d1a2, 0xbc6a033489906e0b, 0x3fef9b66affed31b,
    0xbc9556522a2fbd0e, 0x3fef9301d0125b51, 0xbc5080ef8c4eea55, 0x3fef8abdc06c31cc,
    0xbc91c923b9d5f416, 0x3fef829aaea92de0, 0x3c80d3e3e95c55af, 0x3fef7a98c8a58e51,
    0xbc801b15eaa59348, 0x3fef72b83c7d517b, 0xbc8f1ff055de323d, 0x3fef6af9388c8dea,
    0x3c8b898c3f1353bf, 0x3fef635beb6fcb75, 0xbc96d99c7611eb26, 0x3fef5be084045cd4,
    0x3c9aecf73e3a2f60, 0x3fef54873168b9aa, 0xbc8fe782cb86389d, 0x3fef4d5022fcd91d,
    0x3c8a6f4144a6c38d, 0x3fef463b88628cd6, 0x3c807a05b0e4047d, 0x3fef3f49917ddc96,
    0x3c968efde3a8a894, 0x3fef387a6e756238, 0x3c875e18f274487d, 0x3fef31ce4fb2a63f,
    0x3c80472b981fe7f2, 0x3fef2b4565e27cdd, 0xbc96b87b3f71085e, 0x3fef24dfe1f56381,
    0x3c82f7e16d09ab31, 0x3fef1e9df51fdee1, 0xbc3d219b1a6fbffa, 0x3fef187fd0dad990,
    0x3c8b3782720c0ab4, 0x3fef1285a6e4030b, 0x3c6e149289cecb8f, 0x3fef0cafa93e2f56,
    0x3c834d754db0abb6, 0x3fef06fe0a31b715, 0x3c864201e2ac744c, 0x3fef0170fc4cd831,
    0x3c8fdd395dd3f84a, 0x3feefc08b26416ff, 0xbc86a3803b8e5b04, 0x3feef6c55f929ff1,
    0xbc924aedcc4b5068, 0x3feef1a7373aa9cb, 0xbc9907f81b512d8e, 0x3feeecae6d05d866,
    0xbc71d1e83e9436d2, 0x3feee7db34e59ff7, 0xbc991919b3ce1b15, 0x3feee32dc313a8e5,
    0x3c859f48a72a4c6d, 0x3feedea64c123422, 0xbc9312607a28698a, 0x3feeda4504ac801c,
    0xbc58a78f4817895b, 0x3feed60a21f72e2a, 0xbc7c2c9b67499a1b, 0x3feed1f5d950a897,
    0x3c4363ed60c2ac11, 0x3feece086061892d, 0x3c9666093b0664ef, 0x3feeca41ed1d0057,
    0x3c6ecce1daa10379, 0x3feec6a2b5c13cd0, 0x3c93ff8e3f0f1230, 0x3feec32af0d7d3de,
    0x3c7690cebb7aafb0, 0x3feebfdad5362a27, 0x3c931dbdeb54e077, 0x3feebcb299fddd0d,
    0xbc8f94340071a38e, 0x3feeb9b2769d2ca7, 0xbc87deccdc93a349, 0x3feeb6daa2cf6642,
    0xbc78dec6bd0f385f, 0x3feeb42b569d4f82, 0xbc861246ec7b5cf6, 0x3feeb1a4ca5d920f,
    0x3c93350518fdd78e, 0x3feeaf4736b527da, 0x3c7b98b72f8a9b05, 0x3feead12d497c7fd,
    0x3c9063e1e21c5409, 0x3feeab07dd485429, 0x3c34c7855019c6ea, 0x3feea9268a5946b7,
    0x3c9432e62b64c035, 0x3feea76f15ad2148, 0xbc8ce44a6199769f, 0x3feea5e1b976dc09,
    0xbc8c33c53bef4da8, 0x3feea47eb03a5585, 0xbc845378892be9ae, 0x3feea34634ccc320,
    0xbc93cedd78565858, 0x3feea23882552225, 0x3c5710aa807e1964, 0x3feea155d44ca973,
    0xbc93b3efbf5e2228, 0x3feea09e667f3bcd, 0xbc6a12ad8734b982, 0x3feea012750bdabf,
    0xbc6367efb86da9ee, 0x3fee9fb23c651a2f, 0xbc80dc3d54e08851, 0x3fee9f7df9519484,
    0xbc781f647e5a3ecf, 0x3fee9f75e8ec5f74, 0xbc86ee4ac08b7db0, 0x3fee9f9a48a58174,
    0xbc8619321e55e68a, 0x3fee9feb564267c9, 0x3c909ccb5e09d4d3, 0x3feea0694fde5d3f,
    0xbc7b32dcb94da51d, 0x3feea11473eb0187, 0x3c94ecfd5467c06b, 0x3feea1ed0130c132,
    0x3c65ebe1abd66c55, 0x3feea2f336cf4e62, 0xbc88a1c52fb3cf42, 0x3feea427543e1a12,
    0xbc9369b6f13b3734, 0x3feea589994cce13, 0xbc805e843a19ff1e, 0x3feea71a4623c7ad,
    0xbc94d450d872576e, 0x3feea8d99b4492ed, 0x3c90ad675b0e8a00, 0x3feeaac7d98a6699,
    0x3c8db72fc1f0eab4, 0x3feeace5422aa0db, 0xbc65b6609cc5e7ff, 0x3feeaf3216b5448c,
    0x3c7bf68359f35f44, 0x3feeb1ae99157736, 0xbc93091fa71e3d83, 0x3feeb45b0b91ffc6,
    0xbc5da9b88b6c1e29, 0x3feeb737b0cdc5e5, 0xbc6c23f97c90b959, 0x3feeba44cbc8520f,
    0xbc92434322f4f9aa, 0x3feebd829fde4e50, 0xbc85ca6cd7668e4b, 0x3feec0f170ca07ba,
    0x3c71affc2b91ce27, 0x3feec49182a3f090, 0x3c6dd235e10a73bb, 0x3feec86319e32323,
    0xbc87c50422622263, 0x3feecc667b5de565, 0x3c8b1c86e3e231d5, 0x3feed09bec4a2d33,
    0xbc91bbd1d3bcbb15, 0x3feed503b23e255d, 0x3c90cc319cee31d2, 0x3feed99e1330b358,
    0x3c8469846e735ab3, 0x3feede6b5579fdbf, 0xbc82dfcd978e9db4, 0x3feee36bbfd3f37a,
    0x3c8c1a7792cb3387, 0x3feee89f995ad3ad, 0xbc907b8f4ad1d9fa, 0x3feeee07298db666,
    0xbc55c3d956dcaeba, 0x3feef3a2b84f15fb, 0xbc90a40e3da6f640, 0x3feef9728de5593a,
    0xbc68d6f438ad9334, 0x3feeff76f2fb5e47, 0xbc91eee26b588a35, 0x3fef05b030a1064a,
    0x3c74ffd70a5fddcd, 0x3fef0c1e904bc1d2, 0xbc91bdfbfa9298ac, 0x3fef12c25bd71e09,
    0x3c736eae30af0cb3, 0x3fef199bdd85529c, 0x3c8ee3325c9ffd94, 0x3fef20ab5fffd07a,
    0x3c84e08fd10959ac, 0x3fef27f12e57d14b, 0x3c63cdaf384e1a67, 0x3fef2f6d9406e7b5,
    0x3c676b2c6c921968, 0x3fef3720dcef9069, 0xbc808a1883ccb5d2, 0x3fef3f0b555dc3fa,
    0xbc8fad5d3ffffa6f, 0x3fef472d4a07897c, 0xbc900dae3875a949, 0x3fef4f87080d89f2,
    0x3c74a385a63d07a7, 0x3fef5818dcfba487, 0xbc82919e2040220f, 0x3fef60e316c98398,
    0x3c8e5a50d5c192ac, 0x3fef69e603db3285, 0x3c843a59ac016b4b, 0x3fef7321f301b460,
    0xbc82d52107b43e1f, 0x3fef7c97337b9b5f, 0xbc892ab93b470dc9, 0x3fef864614f5a129,
    0x3c74b604603a88d3, 0x3fef902ee78b3ff6, 0x3c83c5ec519d7271, 0x3fef9a51fbc74c83,
    0xbc8ff7128fd391f0, 0x3fefa4afa2a490da, 0xbc8dae98e223747d, 0x3fefaf482d8e67f1,
    0x3c8ec3bc41aa2008, 0x3fefba1bee615a27, 0x3c842b94c3a9eb32, 0x3fefc52b376bba97,
    0x3c8a64a931d185ee, 0x3fefd0765b6e4540, 0xbc8e37bae43be3ed, 0x3fefdbfdad9cbe14,
    0x3c77893b4d91cd9d, 0x3fefe7c1819e90d8, 0x3c5305c14160cc89, 0x3feff3c22b8f71f1,
];

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[cfg_attr(
        all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"),
        target_feature(enable = "fma,avx2")
    )]
    fn mismatches(xs: &[f64]) -> Vec<(f64, f64, f64)> {
        xs.iter()
            .map(|&x| (x, exp_fma(x), x.exp()))
            .filter(|(_, a, b)| a.to_bits() != b.to_bits() && !(a.is_nan() && b.is_nan()))
            .collect()
    }

    /// Bit for bit equal to `f64::exp` where [`available`]: the kernel's range (x <= 0,
    /// mostly -40..0), the whole fast path, its edges and the special inputs.
    #[test]
    fn equals_the_c_library_bit_for_bit() {
        if !available() {
            eprintln!("exp_fma: not used on this machine (no FMA/AVX2 or not glibc)");
            return;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut xs: Vec<f64> = (0..1_000_000)
            .map(|i| match i % 4 {
                0 => -rng.random_range(0.0..40.0),
                1 => rng.random_range(-745.0..710.0),
                2 => -rng.random_range(0.0f64..1e-3),
                _ => f64::from_bits(rng.random::<u64>()),
            })
            .collect();
        for e in [-54.0f64, 9.0] {
            let edge = 2f64.powf(e);
            for s in [-1.0, 1.0] {
                let x = s * edge;
                xs.extend([
                    x,
                    f64::from_bits(x.to_bits() - 1),
                    f64::from_bits(x.to_bits() + 1),
                ]);
            }
        }
        xs.extend([
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -745.2,
            709.8,
            f64::MIN_POSITIVE,
        ]);
        // SAFETY: `available()` checked that the CPU has FMA and AVX2.
        #[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
        let bad = unsafe { mismatches(&xs) };
        #[cfg(not(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu")))]
        let bad = mismatches(&xs);
        assert!(
            bad.is_empty(),
            "{} of {}: {:?}",
            bad.len(),
            xs.len(),
            &bad[..bad.len().min(5)]
        );
    }
}
