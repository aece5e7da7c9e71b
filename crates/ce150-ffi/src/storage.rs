//! Caller-provided storage: opaque blocks of `uint64_t` words (so that C gives them the
//! alignment of the Rust values inside), each starting with a magic word naming its kind, which an
//! initialiser writes and every other call checks before it reads the rest.
//!
//! Reading a block's first word from memory C never initialised is what detects it: C
//! hands over bytes, and whatever they hold is compared, never trusted. A block whose magic
//! word is right holds what the initialiser wrote, or a `memcpy` of it (the state blocks are
//! made to be copied for logging and restore); the state's one field with invalid bit patterns,
//! a `bool`, is checked on every step as well.

use core::mem::{align_of, size_of};

use crate::status::{
    CE150_ERR_ALIGNMENT, CE150_ERR_NOT_INITIALISED, CE150_ERR_NULL, CE150_ERR_SIZE, Refusal,
    ce150_status,
};

/// Alignment every storage block needs, bytes: that of `uint64_t` and `double` on the targets
/// the library is built for (the opaque types in the header have it already).
pub const CE150_ALIGN: usize = 8;

/// `0xCE15` and the block layout's version (01) in the upper 24 bits, the [`Kind`] in the low
/// byte: blocks of another layout or kind read as uninitialised, with one comparison.
const MAGIC: u32 = 0xCE15_0100;

/// What a block holds, after the magic word.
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
            magic: MAGIC | kind as u32,
            body,
        })
    };
    Ok(())
}

/// The magic word of a block of `kind`.
#[inline(always)]
pub(crate) const fn magic_of(kind: Kind) -> u32 {
    MAGIC | kind as u32
}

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
    if magic != MAGIC | kind as u32 {
        return Err(CE150_ERR_NOT_INITIALISED);
    }
    Ok(b)
}
