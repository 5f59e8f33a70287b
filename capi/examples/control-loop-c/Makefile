# The C control loop, for one board per invocation:
#   make BOARD=mps2        (Cortex-M4F, QEMU mps2-an386;  host-sim --target m4f)
#   make BOARD=microbit    (Cortex-M0,  QEMU microbit;    host-sim --target m0)
#   make BOARD=lm3s6965    (Cortex-M3,  QEMU lm3s6965evb; host-sim --target m3)
# `make BOARD=<board> fault-test` builds the fault-path check, and
# `make link-test` the host program that checks the protocol's error paths
# on a board (against the host build of the library,
# `cargo build --release -p intent-capi`).
# It links the C library built for the board's target beforehand:
#   cargo build --release -p intent-capi --target <TRIPLE>
# The image goes to target/control-loop-c/<BOARD>/control-loop-c.elf under
# the workspace root.

BOARD ?= mps2
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/../../..)
HERE := $(ROOT)/capi/examples/control-loop-c

ifeq ($(BOARD),mps2)
  TRIPLE := thumbv7em-none-eabihf
  ARCH := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
  DEFINE := -DBOARD_MPS2
  UART := uart_mps2.c
else ifeq ($(BOARD),microbit)
  TRIPLE := thumbv6m-none-eabi
  ARCH := -mcpu=cortex-m0 -mthumb -mfloat-abi=soft
  DEFINE := -DBOARD_MICROBIT
  UART := uart_nrf51.c
else ifeq ($(BOARD),lm3s6965)
  TRIPLE := thumbv7m-none-eabi
  ARCH := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
  DEFINE := -DBOARD_LM3S6965
  UART := uart_pl011.c
else
  $(error unknown BOARD '$(BOARD)': mps2, microbit or lm3s6965)
endif

CC := arm-none-eabi-gcc
SIZE := arm-none-eabi-size
LIB := $(ROOT)/target/$(TRIPLE)/release/libintent_capi.a
OUT := $(ROOT)/target/control-loop-c/$(BOARD)
ELF := $(OUT)/control-loop-c.elf

SRCS := main.c uart.c $(UART) clock.c startup.c
OBJS := $(addprefix $(OUT)/,$(SRCS:.c=.o))

# -masm-syntax-unified: the inline assembly is in unified syntax (GCC
# assumes divided syntax for Thumb-1 otherwise).
CFLAGS := $(ARCH) $(DEFINE) -std=c11 -Wall -Wextra -Wpedantic -Werror -Os -g \
  -ffunction-sections -fdata-sections -ffreestanding -masm-syntax-unified \
  -I$(ROOT)/capi/include -MMD -MP
# No C library and no C start files: startup.c is the reset code, and the
# Rust library brings the only run-time routines anything calls (memcpy,
# memset, the __aeabi_* helpers: compiler_builtins, weak and hidden), so
# newlib's would be duplicates. libgcc comes last for whatever GCC's own
# code generation asks for and the library lacks.
LDFLAGS := $(ARCH) -nostdlib -Wl,--gc-sections -Wl,--no-warn-rwx-segments -Wl,-z,noexecstack \
  -T$(HERE)/memory-$(BOARD).ld -T$(HERE)/link.ld -Wl,-Map=$(OUT)/control-loop-c.map

.PHONY: all clean size fault-test link-test
all: $(ELF)

$(ELF): $(OBJS) $(LIB) $(HERE)/link.ld $(HERE)/memory-$(BOARD).ld
	$(CC) $(LDFLAGS) -o $@ $(OBJS) $(LIB) -lgcc

$(OUT)/%.o: $(HERE)/src/%.c | $(OUT)
	$(CC) $(CFLAGS) -c -o $@ $<

$(OUT):
	mkdir -p $@

$(LIB):
	@echo "no $(LIB): build it with cargo build --release -p intent-capi --target $(TRIPLE)" >&2
	@false

# The fault path's check (src/fault_test.c): the same startup, clock and
# UART code and an undefined instruction; no controller library.
FAULT_ELF := $(OUT)/fault-test.elf
FAULT_OBJS := $(addprefix $(OUT)/,fault_test.o uart.o $(UART:.c=.o) clock.o startup.o)
fault-test: $(FAULT_ELF)
$(FAULT_ELF): $(FAULT_OBJS) $(HERE)/link.ld $(HERE)/memory-$(BOARD).ld
	$(CC) $(subst control-loop-c.map,fault-test.map,$(LDFLAGS)) -o $@ $(FAULT_OBJS) -lgcc

# The protocol check (test/link_test.c): a host program, so the host's
# compiler and the host build of the library.
HOSTCC ?= cc
HOST_LIB := $(ROOT)/target/release/libintent_capi.a
LINK_TEST := $(ROOT)/target/control-loop-c/link_test
link-test: $(LINK_TEST)
$(LINK_TEST): $(HERE)/test/link_test.c $(HOST_LIB) $(ROOT)/capi/include/intent.h
	mkdir -p $(dir $@)
	$(HOSTCC) -std=c11 -Wall -Wextra -Wpedantic -Werror -O2 -I$(ROOT)/capi/include -o $@ $< \
	  $(HOST_LIB) -lm -lpthread -ldl

$(HOST_LIB):
	@echo "no $(HOST_LIB): build it with cargo build --release -p intent-capi" >&2
	@false

size: $(ELF)
	$(SIZE) -A $(ELF)

clean:
	rm -rf $(OUT)

-include $(OBJS:.o=.d) $(OUT)/fault_test.d
