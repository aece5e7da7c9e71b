//! Caller-provided storage: opaque blocks of `uint64_t` words (so that C gives them the
//! alignment of the Rust values inside), each starting with a magic word naming its kind, which an
//! initialiser writes and every other call checks before it reads the rest.
//!
//! Reading a block's first word from memory C never initialised is what detects it: C
//! hands over bytes, and whatever they hold is compared, never trusted. A block whose magic
//! word is right holds what the initialiser wrote, or a `memcpy` of it (the state blocks are
//! made to be copied for logging and restore). The state has no field with invalid bit patterns
//! (its cut flag is a word, not a `bool`), so a corrupted copy is still a state: it can hold
//! wrong numbers, never undefined behaviour.

use core::mem::{align_of, size_of};

use crate::status::{
    CE150_ERR_ALIGNMENT, CE150_ERR_NOT_INITIALISED, CE150_ERR_NULL, CE150_ERR_SIZE, Refusal,
    ce150_status,
};

/// Alignment every storage block needs, bytes: that of `uint64_t` and `double` on the targets
/// the library is built for (the opaque types in the header have it already).
pub const CE150_ALIGN: usize = 8;

/// The block layout's version (`0xD`, the high nibble; `0xC` before the ESO's rate state
/// grew the state) and the [`Kind`] (the low nibble) make a
/// byte `v`; a block's magic word is `v` in bytes 1 and 3 (`0xv00v00`): blocks of another
/// layout or kind read as uninitialised, with one comparison. The pattern is one of the Thumb-2
/// immediates, so the step compares with it without making a 32-bit constant (two instructions
/// for each of the two words on a Cortex-M4F). A state block's magic word is its controller's
/// rotated left by a byte (`0x00v00v`, [`magic_of`]), so that a step checks both blocks' magic
/// words with one comparison with zero ([`pair`]).
const VERSION: u32 = 0xD0;

/// The byte by which a state's magic word is its controller's rotated.
const STATE_ROTATION: u32 = 8;

/// What a block holds, after the magic word. Each state's kind is its controller's plus one
/// ([`magic_of`] relies on it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub(crate) enum Kind {
    Config = 1,
    ControllerF32 = 2,
    StateF32 = 3,
    ControllerF64 = 4,
    StateF64 = 5,
    ControllerQ24 = 6,
    StateQ24 = 7,
    PlantF32 = 8,
    PlantF64 = 9,
}

/// A block's layout: the magic word (with the kind), then the value.
#[repr(C)]
pub(crate) struct Block<T> {
    magic: u32,
    pub body: T,
}

/// Whether `p` is null or not aligned to `O`'s alignment.
#[inline(always)]
fn check_pointer<O>(p: *const O) -> Result<(), ce150_status> {
    if p.is_null() {
        Err(CE150_ERR_NULL)
    } else if (p as usize) & (align_of::<O>() - 1) != 0 {
        Err(CE150_ERR_ALIGNMENT)
    } else {
        Ok(())
    }
}

/// Writes `body` into the opaque block `p` of type `O`, whose size the caller states as `size`
/// (its `sizeof`, to catch a header that is not the library's).
///
/// # Safety
/// `p` is null or points to `size` writable bytes.
pub(crate) unsafe fn init<O, T>(
    p: *mut O,
    size: usize,
    kind: Kind,
    body: T,
) -> Result<(), Refusal> {
    const {
        assert!(size_of::<Block<T>>() <= size_of::<O>());
        assert!(align_of::<Block<T>>() <= align_of::<O>());
        assert!(align_of::<O>() == CE150_ALIGN);
    }
    check_pointer(p).map_err(Refusal::bare)?;
    if size != size_of::<O>() {
        return Err(Refusal::bare(CE150_ERR_SIZE));
    }
    // SAFETY: `p` is non-null, aligned for `O` and so for `Block<T>` (asserted above), and the
    // caller's `size` bytes, which are `size_of::<O>()` and so hold a `Block<T>`, are writable;
    // `write` does not read or drop the old contents.
    unsafe {
        p.cast::<Block<T>>().write(Block {
            magic: magic_of(kind),
            body,
        })
    };
    Ok(())
}

/// The magic word of a block of `kind`: `0xv00v00` with `v` = [`VERSION`] | kind, except for a
/// state, whose word is its controller's rotated left by [`STATE_ROTATION`] bits (`0x00D200D2`
/// for a `float` one). No word rotated right by that is another kind's: every other word has
/// its low byte zero, and a state's rotated back names its own controller.
#[inline(always)]
pub(crate) const fn magic_of(kind: Kind) -> u32 {
    // Not recursive (a state's controller is the kind before it), so that it is inlined and
    // folds to a constant: a call each step otherwise, about ten instructions on a Cortex-M4F.
    match kind {
        Kind::StateF32 | Kind::StateF64 | Kind::StateQ24 => {
            word(VERSION | (kind as u32 - 1)).rotate_left(STATE_ROTATION)
        }
        _ => word(VERSION | kind as u32),
    }
}

/// The byte `v` in bytes 1 and 3.
#[inline(always)]
const fn word(v: u32) -> u32 {
    (v << 8) | (v << 24)
}

/// Zero if and only if `controller` is the magic word of a controller block of kind `kind` and
/// `state` that of a state block of the same flavour: every other pair of words gives another
/// value (`pairs_are_unique` checks every pair of kinds). Written so that a Cortex-M4F needs one
/// exclusive or of a rotated word for the state, and one for the controller's constant.
#[inline(always)]
pub(crate) const fn pair(kind: Kind, controller: u32, state: u32) -> u32 {
    (controller ^ magic_of(kind)) | (controller ^ state.rotate_right(STATE_ROTATION))
}

/// The size of the smallest block of any kind, bytes: the header every kind starts with, the
/// only part read before the magic word says which kind a block is, is far shorter.
#[cfg(test)]
const SMALLEST_BLOCK: usize = 32 * 8;

/// The magic word at the start of block `b`, read as a plain integer.
///
/// # Safety
/// `b` is non-null, aligned, and points to at least a `Block<T>`'s readable bytes.
#[inline(always)]
pub(crate) unsafe fn magic<T>(b: *const Block<T>) -> u32 {
    // SAFETY: the caller's contract; every bit pattern is a `u32`, and no reference is formed.
    unsafe { (&raw const (*b).magic).read() }
}

/// Checks `p`'s pointer, magic word and kind; then it may be read as a `Block<T>`.
///
/// # Safety
/// `p` is null or points to a readable `O` (initialised by C or not).
#[inline(always)]
pub(crate) unsafe fn check<O, T>(p: *const O, kind: Kind) -> Result<*const Block<T>, ce150_status> {
    const {
        assert!(size_of::<Block<T>>() <= size_of::<O>());
        assert!(align_of::<Block<T>>() <= align_of::<O>());
    }
    check_pointer(p)?;
    let b = p.cast::<Block<T>>();
    // SAFETY: `p` is non-null, aligned, and points to at least a `Block<T>`'s bytes (the
    // caller's contract and the size assertion); the leading `u32` is read as a plain integer,
    // which every bit pattern is, without forming a reference to the block.
    let magic = unsafe { (&raw const (*b).magic).read() };
    if magic != magic_of(kind) {
        return Err(CE150_ERR_NOT_INITIALISED);
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    const KINDS: [Kind; 9] = [
        Kind::Config,
        Kind::ControllerF32,
        Kind::StateF32,
        Kind::ControllerF64,
        Kind::StateF64,
        Kind::ControllerQ24,
        Kind::StateQ24,
        Kind::PlantF32,
        Kind::PlantF64,
    ];

    /// Every kind's magic word is its own, and for each flavour's controller of all ordered
    /// pairs of kinds only that controller with its own flavour's state passes `pair` (a
    /// swapped pair fails, and so does a controller and state of another flavour).
    #[test]
    fn pairs_are_unique() {
        for (i, &a) in KINDS.iter().enumerate() {
            for &b in &KINDS[i + 1..] {
                assert_ne!(magic_of(a), magic_of(b), "{a:?} {b:?}");
            }
        }
        let flavours = [
            (Kind::ControllerF32, Kind::StateF32),
            (Kind::ControllerF64, Kind::StateF64),
            (Kind::ControllerQ24, Kind::StateQ24),
        ];
        for (controller, state) in flavours {
            let mut passed = 0;
            for &a in &KINDS {
                for &b in &KINDS {
                    let ok = pair(controller, magic_of(a), magic_of(b)) == 0;
                    assert_eq!(
                        ok,
                        (a, b) == (controller, state),
                        "{controller:?}: {a:?} {b:?}"
                    );
                    passed += usize::from(ok);
                }
                // A block of this kind with a never-initialised (zeroed or erased) partner.
                for junk in [0, u32::MAX] {
                    assert_ne!(pair(controller, magic_of(a), junk), 0, "{a:?}");
                    assert_ne!(pair(controller, junk, magic_of(a)), 0, "{a:?}");
                }
            }
            assert_eq!(passed, 1);
        }
        assert_eq!(magic_of(Kind::StateF32), 0x00D2_00D2);
        for (controller, state) in flavours {
            assert_eq!(
                magic_of(controller),
                0xD000_D000 | ((controller as u32) * 0x0100_0100)
            );
            assert_eq!(magic_of(state), magic_of(controller).rotate_left(8));
        }
    }

    /// The smallest block is the smallest opaque type of the header.
    #[test]
    fn smallest_block_is_the_smallest() {
        use crate::*;
        let sizes = [
            size_of::<ce150_config>(),
            size_of::<ce150_f32_controller>(),
            size_of::<ce150_f32_state>(),
            size_of::<ce150_f64_controller>(),
            size_of::<ce150_f64_state>(),
            size_of::<ce150_q24_controller>(),
            size_of::<ce150_q24_state>(),
            size_of::<ce150_f32_plant>(),
            size_of::<ce150_f64_plant>(),
        ];
        assert_eq!(sizes.into_iter().min(), Some(SMALLEST_BLOCK));
    }
}
