# The C example: the Rust static library linked by arm-none-eabi-gcc into a C program with its
# own startup code and linker script, running the Rust firmware's closed loop under QEMU.
#
#   make TARGET=m4f   Cortex-M4F (QEMU mps2-an386): the float controller
#   make TARGET=m0    Cortex-M0  (QEMU microbit):   the Q7.24 controller
#   make TARGET=m4f run
#
# The library is built as the Rust firmware is (fat LTO, one codegen unit; opt-level 3 on the
# M4F, "z" on the M0). scripts/check-ffi.sh runs both and compares them with the firmware.
TARGET ?= m4f
ROOT := ../..
OUT ?= $(ROOT)/target/c-example/$(TARGET)
CC := arm-none-eabi-gcc

ifeq ($(TARGET),m4f)
  RUST_TARGET := thumbv7em-none-eabihf
  OPT := 3
  CPU := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
  LDSCRIPT := mps2-an386.ld
  DEFS :=
  MACHINE := -machine mps2-an386 -cpu cortex-m4
else ifeq ($(TARGET),m0)
  RUST_TARGET := thumbv6m-none-eabi
  OPT := z
  CPU := -mcpu=cortex-m0 -mthumb -mfloat-abi=soft
  LDSCRIPT := microbit.ld
  DEFS := -DCE150_EXAMPLE_FIXED
  MACHINE := -machine microbit -cpu cortex-m0
else
  $(error TARGET must be m4f or m0)
endif

RUST_DIR := $(ROOT)/target/c-example/rust-opt-$(OPT)
LIB := $(RUST_DIR)/$(RUST_TARGET)/release/libce150.a
ELF := $(OUT)/closed-loop.elf
CFLAGS := $(CPU) -std=c99 -O2 -g -Wall -Wextra -Wpedantic -Werror -ffreestanding \
  -ffunction-sections -fdata-sections -I$(ROOT)/include $(DEFS)
LDFLAGS := $(CPU) -nostartfiles -nostdlib -T $(LDSCRIPT) -Wl,--gc-sections -Wl,-z,noexecstack

.PHONY: all run lib $(LIB)
all: $(ELF)

# Always asks cargo, which rebuilds only what changed.
$(LIB):
	CARGO_PROFILE_RELEASE_OPT_LEVEL=$(OPT) CARGO_PROFILE_RELEASE_LTO=true \
	CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 CARGO_PROFILE_RELEASE_DEBUG=true \
	cargo rustc --quiet --manifest-path $(ROOT)/Cargo.toml -p ce150-ffi --release \
	  --target $(RUST_TARGET) --crate-type staticlib --target-dir $(RUST_DIR)

$(ELF): main.c startup.c $(LDSCRIPT) $(ROOT)/include/ce150.h $(LIB)
	mkdir -p $(OUT)
	$(CC) $(CFLAGS) $(LDFLAGS) startup.c main.c $(LIB) -lgcc -o $@

run: $(ELF)
	qemu-system-arm $(MACHINE) -nographic -monitor none -serial none \
	  -semihosting-config enable=on,target=native -icount shift=0 -kernel $(ELF)
