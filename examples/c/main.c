/* The Rust firmware's closed loop (crates/ce150-firmware/src/lib.rs) written in C against the
 * C API: the actuator-aware controller at 1 kHz, the float plant from the library, hovering at
 * (0, 0), then a step to elevation 10°, azimuth 30° at 0.5 s, for 6 s. The float controller
 * on the Cortex-M4F, the Q7.24 one (CE150_EXAMPLE_FIXED) on the Cortex-M0.
 *
 * Prints over semihosting what the firmware prints: the FNV-1a checksum of every command and
 * of the plant's (ψ, φ) at every sample (the same as the firmware's, bit for bit), the final
 * errors, and the replay of samples 500–749 through the step alone from a memcpy'd snapshot of
 * the state (its checksum and its instructions per step from SysTick, which counts
 * instructions under `qemu -icount shift=0`). */
#include <stddef.h>
#include <stdint.h>

#include "ce150.h"

#define STEPS 6000
#define RECORD_FROM 500
#define RECORDED 250

void ce150_example_exit(int ok);

/* --- Semihosting: a string to the host's stdout, and the exit. ------------------------- */

static int semihost(int op, const void *arg) {
  register int r0 __asm("r0") = op;
  register const void *r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

static void put(const char *s) { semihost(0x04, s); /* SYS_WRITE0 */ }

void ce150_example_exit(int ok) {
  /* SYS_EXIT with ADP_Stopped_ApplicationExit (QEMU exits 0) or RunTimeErrorUnknown (1). */
  semihost(0x18, (const void *)(uintptr_t)(ok ? 0x20026 : 0x20023));
  for (;;) {
  }
}

/* A small formatter: text, hex words and signed decimals with a fixed number of decimals. */
static char line[256];
static size_t len;

static void text(const char *s) {
  while (*s && len < sizeof line - 1) line[len++] = *s++;
}

static void hex(uint32_t w) {
  for (int i = 7; i >= 0; i--) {
    char c[2] = {"0123456789abcdef"[(w >> (4 * i)) & 0xf], 0};
    text(c);
  }
}

/* `v` / 10^decimals, printed with that many decimals. */
static void decimal(int64_t v, int decimals) {
  char buf[24];
  int n = 0, neg = v < 0;
  uint64_t u = neg ? (uint64_t)(-v) : (uint64_t)v;
  do {
    buf[n++] = (char)('0' + u % 10);
    u /= 10;
    if (n == decimals) buf[n++] = '.';
  } while (u != 0 || n < decimals + (decimals > 0 ? 2 : 1));
  if (neg) buf[n++] = '-';
  while (n > 0) {
    char c[2] = {buf[--n], 0};
    text(c);
  }
}

static void flush(void) {
  line[len++] = '\n';
  line[len] = 0;
  put(line);
  len = 0;
}

static void fail(const char *what, ce150_status s, const ce150_error *e) {
  text("error: ");
  text(what);
  text(": ");
  text(ce150_status_message(s));
  if (e != NULL && e->field[0]) {
    text(" (");
    text(e->field);
    text(")");
  }
  flush();
  ce150_example_exit(0);
}

/* --- The checksum: FNV-1a over 32-bit words, as the firmware's. ------------------------ */

static uint32_t fnv = 0x811c9dc5u;

static void add(uint32_t w) {
  for (int i = 0; i < 4; i++) {
    fnv ^= (w >> (8 * i)) & 0xffu;
    fnv *= 0x01000193u;
  }
}

static uint32_t bits(float x) {
  union {
    float f;
    uint32_t u;
  } b;
  b.f = x;
  return b.u;
}

/* --- SysTick: 24-bit down-counter at the core clock. ----------------------------------- */

#define SYST_CSR (*(volatile uint32_t *)0xE000E010)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018)

static uint32_t elapsed(uint32_t start) { return (start - SYST_CVR) & 0x00FFFFFFu; }

/* 4000 instructions exactly, to calibrate ticks against executed instructions. */
__attribute__((noinline)) static void nops(void) {
  __asm volatile(".rept 4000\n\tnop\n\t.endr" ::: "memory");
}

/* --- The loop. ------------------------------------------------------------------------- */

/* Elevation and azimuth references at sample k, rad: 10.0 * (π/180) is Rust's
 * 10f64.to_radians(), to the bit. */
static const double PI = 3.14159265358979323846;

static ce150_config cfg;
static ce150_f32_plant plant;

#ifdef CE150_EXAMPLE_FIXED
typedef int32_t scalar;
typedef ce150_q24_controller controller;
typedef ce150_q24_state state;
typedef ce150_q24_output output;
#define TARGET "target=cortex-m0 scalar=I8F24"
#define NEW ce150_q24_new
#define RESET ce150_q24_reset
#define STEP ce150_q24_step
static scalar from_f64(double x) {
  int32_t q = 0;
  ce150_q24_from_f64(x, &q);
  return q;
}
static scalar from_f32(float x) {
  int32_t q = 0;
  ce150_q24_from_f32(x, &q);
  return q;
}
static float to_f32(scalar q) { return ce150_q24_to_f32(q); }
static uint32_t word(scalar q) { return (uint32_t)q; }
#else
typedef float scalar;
typedef ce150_f32_controller controller;
typedef ce150_f32_state state;
typedef ce150_f32_output output;
#define TARGET "target=cortex-m4f scalar=F32"
#define NEW ce150_f32_new
#define RESET ce150_f32_reset
#define STEP ce150_f32_step
static scalar from_f64(double x) { return (float)x; }
static scalar from_f32(float x) { return x; }
static float to_f32(scalar x) { return x; }
static uint32_t word(scalar x) { return bits(x); }
#endif

static controller ctl;
static state st, snapshot;
static scalar rec_y[RECORDED][2], rec_r[RECORDED][2];

int main(void) {
  ce150_error err;
  ce150_status s;
  if (ce150_version() != CE150_VERSION) fail("library version", CE150_OK, NULL);

  SYST_RVR = 0x00FFFFFFu;
  SYST_CVR = 0;
  SYST_CSR = 0x5; /* core clock, enabled, no interrupt */
  uint32_t t = SYST_CVR;
  uint32_t empty = elapsed(t);
  t = SYST_CVR;
  nops();
  uint32_t nop_ticks = elapsed(t) - empty;

  if ((s = ce150_config_init(&cfg, sizeof cfg, "actuator-aware", &err)) != CE150_OK)
    fail("configuration", s, &err);
  if ((s = NEW(&ctl, sizeof ctl, &cfg, 1e-3, &err)) != CE150_OK) fail("controller", s, &err);
  if ((s = ce150_f32_plant_new(&plant, sizeof plant, &cfg, &err)) != CE150_OK)
    fail("plant", s, &err);
  double u1, u2;
  if ((s = ce150_config_trim(&cfg, 0.0, &u1, &u2, &err)) != CE150_OK) fail("trim", s, &err);
  float x[CE150_PLANT_STATES];
  if ((s = ce150_f32_plant_hover(&plant, 0.0, 0.0, x)) != CE150_OK) fail("hover", s, NULL);
  if ((s = RESET(&ctl, &st, sizeof st, from_f64(0.0), from_f64(0.0), from_f64(u1),
                 from_f64(u2))) != CE150_OK)
    fail("reset", s, NULL);

  float final_error[2] = {0, 0};
  for (int k = 0; k < STEPS; k++) {
    double r[2] = {k < 500 ? 0.0 : 10.0 * (PI / 180.0), k < 500 ? 0.0 : 30.0 * (PI / 180.0)};
    scalar y[2] = {from_f32(x[CE150_PSI]), from_f32(x[CE150_PHI])};
    scalar rs[2] = {from_f64(r[0]), from_f64(r[1])};
    if (k == RECORD_FROM) snapshot = st; /* a state is plain bytes */
    if (k >= RECORD_FROM && k < RECORD_FROM + RECORDED) {
      rec_y[k - RECORD_FROM][0] = y[0];
      rec_y[k - RECORD_FROM][1] = y[1];
      rec_r[k - RECORD_FROM][0] = rs[0];
      rec_r[k - RECORD_FROM][1] = rs[1];
    }
    output out;
    if ((s = STEP(&ctl, &st, y[0], y[1], rs[0], rs[1], &out)) != CE150_OK)
      fail("step", s, NULL);
    add(word(out.u1));
    add(word(out.u2));
    ce150_f32_plant_step(&plant, x, to_f32(out.u1), to_f32(out.u2), 0.0f, 0.0f, (float)1e-3);
    add(bits(x[CE150_PSI]));
    add(bits(x[CE150_PHI]));
    final_error[0] = x[CE150_PSI] - (float)r[0];
    final_error[1] = x[CE150_PHI] - (float)r[1];
  }

  /* The replay: the recorded samples through the step alone, from the snapshot. */
  st = snapshot;
  uint32_t acc = 0;
  t = SYST_CVR;
  for (int i = 0; i < RECORDED; i++) {
    output out;
    STEP(&ctl, &st, rec_y[i][0], rec_y[i][1], rec_r[i][0], rec_r[i][1], &out);
    acc += word(out.u1);
  }
  uint32_t replay_ticks = elapsed(t) - empty;

  text(TARGET " checksum=");
  hex(fnv);
  text(" final_error_urad=");
  decimal((int64_t)(final_error[0] * 1e9f), 3);
  text(",");
  decimal((int64_t)(final_error[1] * 1e9f), 3);
  text(" replay=");
  hex(acc);
  flush();
  /* Instructions per step = replay ticks · (4000 / nop ticks) / RECORDED, in tenths. */
  text("instructions_per_step=");
  /* (Without -icount SysTick may not advance over the nops: no figure then.) */
  decimal(nop_ticks == 0 ? 0
                         : (int64_t)((uint64_t)replay_ticks * 40000u /
                                     ((uint64_t)nop_ticks * RECORDED)),
          1);
  text(" state_bytes=");
  decimal((int64_t)sizeof(state), 0);
  text(" config_bytes=");
  decimal((int64_t)sizeof(controller), 0);
  flush();
  return 0;
}
