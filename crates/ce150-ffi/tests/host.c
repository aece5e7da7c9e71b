/* The C API from C on the host, under AddressSanitizer and UndefinedBehaviorSanitizer
 * (scripts/check-ffi.sh builds and runs it):
 *   1. the golden trajectory of crates/ce150-core/tests/data (the core's own closed loop in
 *      double, tests/golden.rs) replayed through ce150_f64_* to 1e-9 in every column;
 *   2. the float and Q7.24 controllers through the same loop, against the double one (a bound
 *      on the difference: their arithmetic is not double's);
 *   3. every bad input of the API's contract: null pointers, wrong sizes, misaligned and
 *      never-initialised storage, corrupted state, non-finite arguments, unknown names,
 *      gains out of range and sample times the controller cannot run at, each a status code
 *      naming the field;
 *   4. a state copied with memcpy and restored steps exactly as the original.
 * usage: host GOLDEN_CSV */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "ce150.h"

static int failures = 0;

#define CHECK(cond, ...)                                                   \
  do {                                                                     \
    if (!(cond)) {                                                         \
      fprintf(stderr, "host.c:%d: check failed: %s: ", __LINE__, #cond);   \
      fprintf(stderr, __VA_ARGS__);                                        \
      fprintf(stderr, "\n");                                               \
      failures++;                                                          \
    }                                                                      \
  } while (0)

/* Expect status `want` and, when `field` is not NULL, that the error names it. */
#define EXPECT(call, want, name)                                                    \
  do {                                                                               \
    ce150_error e_;                                                                  \
    memset(&e_, 0x5a, sizeof e_);                                                    \
    ce150_error *err = &e_;                                                          \
    ce150_status got_ = (call);                                                      \
    (void)err;                                                                       \
    CHECK(got_ == (want), "%s returned %d (%s), expected %d", #call, (int)got_,      \
          ce150_status_message(got_), (int)(want));                                  \
    CHECK(names(&e_, got_, (name)), "%s named field \"%.31s\", expected \"%s\"", #call,  \
          e_.field, (name) ? (const char *)(name) : "");                           \
  } while (0)

/* The error record names `want` (NULL: not checked) and carries the status. */
static int names(const ce150_error *e, ce150_status got, const char *want) {
  return want == NULL || (strcmp(e->field, want) == 0 && e->status == got);
}

static const double DEG = 3.14159265358979323846 / 180.0;

static void sine(double t, void *user, double *d) {
  (void)user;
  d[0] = 0.3 * sin(t);
  d[1] = 0.0;
}

static int config(ce150_config *cfg, const char *preset) {
  return ce150_config_init(cfg, sizeof *cfg, preset, NULL) == CE150_OK;
}

/* 1. The golden table: tests/golden.rs's loop (actuator-aware, hover to (20°, 60°), a 0.3 sin t
 * elevation disturbance, 6000 samples at 1 kHz) through the double API. */
static void golden(const char *path) {
  FILE *f = fopen(path, "r");
  CHECK(f != NULL, "cannot open %s", path);
  if (f == NULL) return;
  double table[64][7];
  int rows = 0;
  char line[512];
  /* Bounded: 64 rows of at most 511 characters. */
  if (fgets(line, sizeof line, f) == NULL) line[0] = 0;
  CHECK(strcmp(line, "t,psi,phi,u1,u2,sigma_psi,disturbance_psi\n") == 0, "%s: header %s",
        path, line);
  while (rows < 64 && fgets(line, sizeof line, f) != NULL) {
    int n = sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &table[rows][0], &table[rows][1],
                   &table[rows][2], &table[rows][3], &table[rows][4], &table[rows][5],
                   &table[rows][6]);
    CHECK(n == 7, "%s row %d: %d cells", path, rows + 1, n);
    rows++;
  }
  fclose(f);
  CHECK(rows == 60, "%s: %d rows, expected 60", path, rows);

  ce150_config cfg;
  ce150_f64_controller ctl;
  ce150_f64_state st;
  ce150_f64_plant plant;
  double x[CE150_PLANT_STATES], u1, u2;
  CHECK(config(&cfg, "actuator-aware"), "config");
  CHECK(ce150_f64_new(&ctl, sizeof ctl, &cfg, 1e-3, NULL) == CE150_OK, "new");
  CHECK(ce150_f64_plant_new(&plant, sizeof plant, &cfg, NULL) == CE150_OK, "plant");
  CHECK(ce150_f64_plant_hover(&plant, 0.0, 0.0, x) == CE150_OK, "hover");
  CHECK(ce150_config_trim(&cfg, 0.0, &u1, &u2, NULL) == CE150_OK, "trim");
  CHECK(ce150_f64_reset(&ctl, &st, sizeof st, x[CE150_PSI], x[CE150_PHI], u1, u2) == CE150_OK,
        "reset");
  double t = 0.0, worst = 0.0;
  int row = 0;
  for (int k = 0; k < 6000; k++) {
    ce150_f64_output out;
    ce150_f64_internals in;
    ce150_status s = ce150_f64_step_internals(&ctl, &st, x[CE150_PSI], x[CE150_PHI], 20.0 * DEG,
                                              60.0 * DEG, &out, &in);
    CHECK(s == CE150_OK, "step %d: %s", k, ce150_status_message(s));
    s = ce150_f64_plant_step(&plant, x, out.u1, out.u2, 0.0, 0.0, t, 1e-3, sine, NULL);
    CHECK(s == CE150_OK, "plant step %d", k);
    t += 1e-3;
    if ((k + 1) % 100 == 0 && row < rows) {
      double got[7] = {t, x[CE150_PSI], x[CE150_PHI], out.u1, out.u2, in.elevation.sigma,
                       in.elevation.disturbance};
      for (int j = 0; j < 7; j++) {
        double d = fabs(got[j] - table[row][j]);
        if (d > worst) worst = d;
        CHECK(d <= 1e-9, "golden row %d column %d: table %.17g, C API %.17g", row, j,
              table[row][j], got[j]);
      }
      row++;
    }
  }
  CHECK(row == 60, "compared %d rows", row);
  printf("host: golden table replayed through the double API, worst difference %.3g\n", worst);
}

/* 2. float and Q7.24 through the same loop, against double: the final angles within 0.05°
 * and the RMS command difference below 0.02 MU (their arithmetic differs from double's; the
 * bound is what a correct port must meet, far below a failed one's). */
static void flavours(void) {
  ce150_config cfg;
  ce150_f64_controller c64;
  ce150_f64_state s64;
  ce150_f32_controller c32;
  ce150_f32_state s32;
  ce150_q24_controller cq;
  ce150_q24_state sq;
  ce150_f64_plant plant;
  double x[3][CE150_PLANT_STATES], u1, u2;
  int32_t w[4];
  CHECK(config(&cfg, "actuator-aware"), "config");
  CHECK(ce150_f64_new(&c64, sizeof c64, &cfg, 1e-3, NULL) == CE150_OK, "new f64");
  CHECK(ce150_f32_new(&c32, sizeof c32, &cfg, 1e-3, NULL) == CE150_OK, "new f32");
  CHECK(ce150_q24_new(&cq, sizeof cq, &cfg, 1e-3, NULL) == CE150_OK, "new q24");
  CHECK(ce150_f64_plant_new(&plant, sizeof plant, &cfg, NULL) == CE150_OK, "plant");
  CHECK(ce150_config_trim(&cfg, 0.0, &u1, &u2, NULL) == CE150_OK, "trim");
  for (int i = 0; i < 3; i++) ce150_f64_plant_hover(&plant, 0.0, 0.0, x[i]);
  ce150_f64_reset(&c64, &s64, sizeof s64, 0.0, 0.0, u1, u2);
  ce150_f32_reset(&c32, &s32, sizeof s32, 0.0f, 0.0f, (float)u1, (float)u2);
  ce150_q24_from_f64(u1, &w[0]);
  ce150_q24_from_f64(u2, &w[1]);
  ce150_q24_reset(&cq, &sq, sizeof sq, 0, 0, w[0], w[1]);
  double sum[2] = {0, 0};
  const int n = 6000;
  for (int k = 0; k < n; k++) {
    double r[2] = {k < 500 ? 0.0 : 10.0 * DEG, k < 500 ? 0.0 : 30.0 * DEG};
    ce150_f64_output o64;
    ce150_f32_output o32;
    ce150_q24_output oq;
    ce150_f64_step(&c64, &s64, x[0][CE150_PSI], x[0][CE150_PHI], r[0], r[1], &o64);
    ce150_f32_step(&c32, &s32, (float)x[1][CE150_PSI], (float)x[1][CE150_PHI], (float)r[0],
                   (float)r[1], &o32);
    ce150_q24_from_f64(x[2][CE150_PSI], &w[0]);
    ce150_q24_from_f64(x[2][CE150_PHI], &w[1]);
    ce150_q24_from_f64(r[0], &w[2]);
    ce150_q24_from_f64(r[1], &w[3]);
    CHECK(ce150_q24_step(&cq, &sq, w[0], w[1], w[2], w[3], &oq) == CE150_OK, "q24 %d", k);
    double uq[2] = {ce150_q24_to_f64(oq.u1), ce150_q24_to_f64(oq.u2)};
    sum[0] += (o32.u1 - o64.u1) * (o32.u1 - o64.u1) + (o32.u2 - o64.u2) * (o32.u2 - o64.u2);
    sum[1] += (uq[0] - o64.u1) * (uq[0] - o64.u1) + (uq[1] - o64.u2) * (uq[1] - o64.u2);
    ce150_f64_plant_step(&plant, x[0], o64.u1, o64.u2, 0, 0, 0, 1e-3, NULL, NULL);
    ce150_f64_plant_step(&plant, x[1], o32.u1, o32.u2, 0, 0, 0, 1e-3, NULL, NULL);
    ce150_f64_plant_step(&plant, x[2], uq[0], uq[1], 0, 0, 0, 1e-3, NULL, NULL);
  }
  for (int i = 0; i < 3; i++) {
    CHECK(fabs(x[i][CE150_PSI] - 10.0 * DEG) < 0.05 * DEG &&
              fabs(x[i][CE150_PHI] - 30.0 * DEG) < 0.05 * DEG,
          "flavour %d ends at (%g, %g) deg", i, x[i][CE150_PSI] / DEG, x[i][CE150_PHI] / DEG);
  }
  double rms32 = sqrt(sum[0] / (2.0 * n)), rmsq = sqrt(sum[1] / (2.0 * n));
  CHECK(rms32 < 0.02 && rmsq < 0.02, "RMS command differences f32 %g, q24 %g MU", rms32, rmsq);
  printf("host: float and Q7.24 against double: RMS command difference %.3g and %.3g MU\n",
         rms32, rmsq);
}

/* 3. Bad inputs. */
static void bad_inputs(void) {
  ce150_config cfg;
  ce150_f32_controller ctl;
  ce150_f32_state st;
  ce150_f32_output out;
  ce150_f32_plant plant;
  float xf[CE150_PLANT_STATES];
  double u1, u2;

  /* The configuration. */
  EXPECT(ce150_config_init(NULL, sizeof cfg, "paper", err), CE150_ERR_NULL, NULL);
  EXPECT(ce150_config_init(&cfg, sizeof cfg - 8, "paper", err), CE150_ERR_SIZE, NULL);
  EXPECT(ce150_config_init(&cfg, sizeof cfg, NULL, err), CE150_ERR_NULL, "preset");
  EXPECT(ce150_config_init(&cfg, sizeof cfg, "no-such-preset", err), CE150_ERR_UNKNOWN_PRESET,
         "preset");
  {
    /* A name without a NUL in its first CE150_NAME_LENGTH bytes is read no further. */
    char long_name[CE150_NAME_LENGTH];
    memset(long_name, 'a', sizeof long_name);
    EXPECT(ce150_config_init(&cfg, sizeof cfg, long_name, err), CE150_ERR_UNKNOWN_NAME,
           "preset");
  }
  {
    /* Misaligned storage. */
    static uint64_t raw[CE150_CONFIG_WORDS + 1];
    ce150_config *odd = (ce150_config *)(void *)((char *)raw + 4);
    EXPECT(ce150_config_init(odd, sizeof cfg, "paper", err), CE150_ERR_ALIGNMENT, NULL);
  }
  {
    /* Never initialised: every call on it is refused. */
    ce150_config junk;
    memset(&junk, 0xa5, sizeof junk);
    EXPECT(ce150_config_set_param(&junk, "a_psi", 1e-3, err), CE150_ERR_NOT_INITIALISED, NULL);
    EXPECT(ce150_f32_new(&ctl, sizeof ctl, &junk, 1e-3, err), CE150_ERR_NOT_INITIALISED, NULL);
    EXPECT(ce150_f32_plant_new(&plant, sizeof plant, &junk, err), CE150_ERR_NOT_INITIALISED,
           NULL);
  }
  EXPECT(ce150_config_init(&cfg, sizeof cfg, "paper", err), CE150_OK, "");
  EXPECT(ce150_config_set_param(&cfg, "no_such_param", 1.0, err), CE150_ERR_UNKNOWN_NAME,
         "name");
  EXPECT(ce150_config_set_gain(&cfg, 2, "k", 1.0, err), CE150_ERR_AXIS, "axis");
  EXPECT(ce150_config_set_gain(&cfg, CE150_ELEVATION, "no_such_gain", 1.0, err),
         CE150_ERR_UNKNOWN_NAME, "name");
  EXPECT(ce150_config_trim(&cfg, 0.0, NULL, &u2, err), CE150_ERR_NULL, NULL);
  EXPECT(ce150_config_trim(&cfg, NAN, &u1, &u2, err), CE150_ERR_NON_FINITE, "psi");

  /* Constructors: the core's errors, naming the field. */
  EXPECT(ce150_f32_new(&ctl, sizeof ctl, &cfg, NAN, err), CE150_ERR_CONFIG_NON_FINITE, "dt");
  EXPECT(ce150_f32_new(&ctl, sizeof ctl, &cfg, -1e-3, err), CE150_ERR_CONFIG_NON_POSITIVE,
         "dt");
  EXPECT(ce150_f32_new(&ctl, sizeof ctl, &cfg, 0.5, err),
         CE150_ERR_CONFIG_SAMPLE_TIME_TOO_LONG, "dt");
  EXPECT(ce150_f32_new(NULL, sizeof ctl, &cfg, 1e-3, err), CE150_ERR_NULL, NULL);
  EXPECT(ce150_f32_new(&ctl, sizeof ctl + 1, &cfg, 1e-3, err), CE150_ERR_SIZE, NULL);
  EXPECT(ce150_f32_new(&ctl, sizeof ctl, NULL, 1e-3, err), CE150_ERR_NULL, NULL);
  {
    ce150_config c;
    config(&c, "paper");
    EXPECT(ce150_config_set_gain(&c, CE150_ELEVATION, "k1", -1.0, err), CE150_OK, NULL);
    EXPECT(ce150_f32_new(&ctl, sizeof ctl, &c, 1e-3, err), CE150_ERR_CONFIG_NON_POSITIVE, "k1");
    config(&c, "paper");
    ce150_config_set_gain(&c, CE150_AZIMUTH, "alpha", 1.5, NULL);
    EXPECT(ce150_f32_new(&ctl, sizeof ctl, &c, 1e-3, err), CE150_ERR_CONFIG_OUT_OF_RANGE,
           "alpha");
    config(&c, "paper");
    ce150_config_set_gain(&c, CE150_ELEVATION, "kp", 1.0, NULL);
    EXPECT(ce150_f32_new(&ctl, sizeof ctl, &c, 1e-3, err), CE150_ERR_GAIN_NOT_IN_LAW, "kp");
    /* The observer at l2 = 100/s runs at 1 ms, not at 10 ms (l2·dt > 0.5). */
    config(&c, "actuator-aware");
    ce150_config_set_gain(&c, CE150_ELEVATION, "l2", 100.0, NULL);
    EXPECT(ce150_f32_new(&ctl, sizeof ctl, &c, 1e-3, err), CE150_OK, NULL);
    EXPECT(ce150_f32_new(&ctl, sizeof ctl, &c, 1e-2, err), CE150_ERR_CONFIG_SAMPLE_TIME_TOO_LONG,
           "l2");
    /* Q7.24 refuses a gain whose terms saturate it; float takes it. */
    config(&c, "actuator-aware");
    ce150_config_set_gain(&c, CE150_ELEVATION, "k1", 500.0, NULL);
    ce150_q24_controller q;
    EXPECT(ce150_f32_new(&ctl, sizeof ctl, &c, 1e-3, err), CE150_OK, NULL);
    EXPECT(ce150_q24_new(&q, sizeof q, &c, 1e-3, err), CE150_ERR_CONFIG_UNREPRESENTABLE, "k1");
    /* A bad nominal parameter, named. */
    config(&c, "paper");
    ce150_config_set_param(&c, "t1", 0.0, NULL);
    EXPECT(ce150_f32_new(&ctl, sizeof ctl, &c, 1e-3, err), CE150_ERR_CONFIG_NON_POSITIVE, "t1");
    EXPECT(ce150_f32_plant_new(&plant, sizeof plant, &c, err), CE150_ERR_CONFIG_NON_POSITIVE,
           "t1");
    config(&c, "paper");
    ce150_config_set_param(&c, "a_psi", INFINITY, NULL);
    EXPECT(ce150_f32_new(&ctl, sizeof ctl, &c, 1e-3, err), CE150_ERR_CONFIG_NON_FINITE, "a_psi");
  }

  /* Reset and step. */
  EXPECT(ce150_f32_new(&ctl, sizeof ctl, &cfg, 1e-3, err), CE150_OK, NULL);
  ce150_config_trim(&cfg, 0.0, &u1, &u2, NULL);
  EXPECT(ce150_f32_reset(&ctl, &st, sizeof st, 0.0f, NAN, (float)u1, (float)u2),
         CE150_ERR_NON_FINITE, NULL);
  EXPECT(ce150_f32_reset(&ctl, &st, sizeof st - 1, 0.0f, 0.0f, (float)u1, (float)u2),
         CE150_ERR_SIZE, NULL);
  EXPECT(ce150_f32_reset(NULL, &st, sizeof st, 0.0f, 0.0f, (float)u1, (float)u2),
         CE150_ERR_NULL, NULL);
  {
    ce150_f32_controller junk;
    memset(&junk, 0, sizeof junk);
    EXPECT(ce150_f32_reset(&junk, &st, sizeof st, 0.0f, 0.0f, (float)u1, (float)u2),
           CE150_ERR_NOT_INITIALISED, NULL);
  }
  {
    /* A state never reset: the step refuses it, commanding zero thrust. */
    ce150_f32_state junk;
    memset(&junk, 0xff, sizeof junk);
    EXPECT(ce150_f32_step(&ctl, &junk, 0, 0, 0, 0, &out), CE150_ERR_NOT_INITIALISED, NULL);
    CHECK(out.u1 == 0.0f && out.u2 == 0.0f && out.fault, "refused step commands thrust");
  }
  EXPECT(ce150_f32_reset(&ctl, &st, sizeof st, 0.0f, 0.0f, (float)u1, (float)u2), CE150_OK,
         NULL);
  EXPECT(ce150_f32_step(&ctl, &st, 0, 0, 0, 0, NULL), CE150_ERR_NULL, NULL);
  EXPECT(ce150_f32_step_internals(&ctl, &st, 0, 0, 0, 0, &out, NULL), CE150_OK, NULL);
  {
    ce150_f32_state *odd = (ce150_f32_state *)(void *)((char *)&st + 4);
    EXPECT(ce150_f32_step(&ctl, odd, 0, 0, 0, 0, &out), CE150_ERR_ALIGNMENT, NULL);
  }
  EXPECT(ce150_f32_step(NULL, &st, 0, 0, 0, 0, &out), CE150_ERR_NULL, NULL);
  EXPECT(ce150_f32_step(&ctl, NULL, 0, 0, 0, 0, &out), CE150_ERR_NULL, NULL);
  {
    /* The state handed to the controller block and vice versa: wrong kinds. */
    EXPECT(ce150_f32_step((const ce150_f32_controller *)(const void *)&cfg, &st, 0, 0, 0, 0,
                          &out),
           CE150_ERR_NOT_INITIALISED, NULL);
  }
  {
    /* A smaller block of another kind cast to a bigger one: an f32 state at the very end of a
     * page whose next page is inaccessible (the library is not instrumented by the sanitizers,
     * so a read past the block must fault to be seen), handed to the f64 step. */
    ce150_config c64cfg;
    ce150_f64_controller c64;
    ce150_f64_output o64;
    long page = sysconf(_SC_PAGESIZE);
    char *pages = mmap(NULL, 2 * (size_t)page, PROT_READ | PROT_WRITE,
                       MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    CHECK(pages != MAP_FAILED, "mmap");
    CHECK(mprotect(pages + page, (size_t)page, PROT_NONE) == 0, "mprotect");
    ce150_f32_state *small = (ce150_f32_state *)(void *)(pages + page - sizeof *small);
    memcpy(small, &st, sizeof *small);
    config(&c64cfg, "actuator-aware");
    EXPECT(ce150_f64_new(&c64, sizeof c64, &c64cfg, 1e-3, err), CE150_OK, NULL);
    EXPECT(ce150_f64_step(&c64, (ce150_f64_state *)(void *)small, 0, 0, 0, 0, &o64),
           CE150_ERR_NOT_INITIALISED, NULL);
    munmap(pages, 2 * (size_t)page);
  }
  /* Non-finite measurements are bridged, references held: finite commands, a status. */
  for (int k = 0; k < 10; k++) {
    EXPECT(ce150_f32_step(&ctl, &st, NAN, INFINITY, 0.0f, NAN, &out),
           CE150_ERR_NON_FINITE, NULL);
    CHECK(isfinite(out.u1) && isfinite(out.u2) && fabsf(out.u1) <= 1.0f &&
              fabsf(out.u2) <= 1.0f && out.fault && out.rejected_elevation &&
              out.rejected_azimuth && out.mode == CE150_MODE_BRIDGING,
          "NaN step %d: u = (%g, %g), mode %d", k, out.u1, out.u2, out.mode);
  }
  {
    /* One non-finite argument at a time: a reference alone (held, nothing rejected), a
     * measurement alone (rejected); a finite glitch is the fault policy's, not a status. */
    ce150_f32_state fresh;
    EXPECT(ce150_f32_reset(&ctl, &fresh, sizeof fresh, 0.0f, 0.0f, (float)u1, (float)u2),
           CE150_OK, NULL);
    EXPECT(ce150_f32_step(&ctl, &fresh, 0.0f, 0.0f, 0.0f, NAN, &out), CE150_ERR_NON_FINITE,
           NULL);
    CHECK(isfinite(out.u1) && isfinite(out.u2) && !out.fault, "NaN reference");
    EXPECT(ce150_f32_step(&ctl, &fresh, 0.0f, 0.0f, -INFINITY, 0.0f, &out),
           CE150_ERR_NON_FINITE, NULL);
    CHECK(isfinite(out.u1) && isfinite(out.u2) && !out.fault, "infinite reference");
    EXPECT(ce150_f32_step(&ctl, &fresh, 0.0f, INFINITY, 0.0f, 0.0f, &out),
           CE150_ERR_NON_FINITE, NULL);
    CHECK(out.fault && !out.rejected_elevation && out.rejected_azimuth, "infinite azimuth");
    EXPECT(ce150_f32_step(&ctl, &fresh, 0.0f, 0.0f, 0.0f, 0.0f, &out), CE150_OK, NULL);
    EXPECT(ce150_f32_step(&ctl, &fresh, 0.5f, 0.0f, 0.0f, 0.0f, &out), CE150_OK, NULL);
    CHECK(out.fault && out.rejected_elevation && out.mode == CE150_MODE_BRIDGING,
          "a 0.5 rad glitch is rejected");
    /* The two blocks swapped: neither is what its argument must be. */
    EXPECT(ce150_f32_step((const ce150_f32_controller *)(const void *)&fresh,
                          (ce150_f32_state *)(void *)&ctl, 0, 0, 0, 0, &out),
           CE150_ERR_NOT_INITIALISED, NULL);
    CHECK(out.u1 == 0.0f && out.fault, "swapped blocks");
    /* A float controller and its own state handed to the double step: another flavour. */
    ce150_f64_output o64;
    EXPECT(ce150_f64_step((const ce150_f64_controller *)(const void *)&ctl,
                          (ce150_f64_state *)(void *)&fresh, 0, 0, 0, 0, &o64),
           CE150_ERR_NOT_INITIALISED, NULL);
    CHECK(o64.u1 == 0.0 && o64.fault, "float blocks refused by the double step");
  }
  {
    /* A state of another configuration: zero thrust, a status. */
    ce150_config other;
    ce150_f32_controller c2;
    config(&other, "dob");
    ce150_f32_new(&c2, sizeof c2, &other, 1e-3, NULL);
    EXPECT(ce150_f32_step(&c2, &st, 0, 0, 0, 0, &out), CE150_ERR_FOREIGN_STATE, NULL);
    CHECK(out.u1 == 0.0f && out.mode == CE150_MODE_FOREIGN_STATE, "foreign state");
  }
  {
    /* A corrupted copy, every byte in turn: a wrong magic word is refused (the first 4
       bytes), any other byte is still a state (no field has invalid bit patterns), stepped
       with finite commands inside the limits; never undefined behaviour (the sanitizers). */
    int refused = 0;
    for (size_t i = 0; i < sizeof st; i++) {
      ce150_f32_state bad;
      memcpy(&bad, &st, sizeof st);
      ((unsigned char *)&bad)[i] = 0x7f;
      ce150_status s = ce150_f32_step(&ctl, &bad, 0, 0, 0, 0, &out);
      CHECK(isfinite(out.u1) && isfinite(out.u2), "byte %zu: commands not finite", i);
      CHECK(fabsf(out.u1) <= 1.0f && fabsf(out.u2) <= 1.0f, "byte %zu: commands past 1", i);
      refused += s == CE150_ERR_NOT_INITIALISED;
      CHECK(s == CE150_ERR_NOT_INITIALISED || s == CE150_OK || s == CE150_ERR_FOREIGN_STATE,
            "byte %zu: status %d", i, (int)s);
    }
    CHECK(refused == 4, "%d corrupted bytes refused, expected the magic word's 4", refused);
  }

  /* The plant. */
  EXPECT(ce150_f32_plant_new(&plant, sizeof plant, &cfg, err), CE150_OK, NULL);
  EXPECT(ce150_f32_plant_hover(&plant, 0, 0, NULL), CE150_ERR_NULL, NULL);
  EXPECT(ce150_f32_plant_hover(&plant, NAN, 0, xf), CE150_ERR_NON_FINITE, NULL);
  EXPECT(ce150_f32_plant_hover(&plant, 0, 0, xf), CE150_OK, NULL);
  EXPECT(ce150_f32_plant_step(&plant, xf, 0.5f, 0.0f, 0, 0, NAN), CE150_ERR_NON_FINITE, NULL);
  EXPECT(ce150_f32_plant_step(&plant, xf, NAN, 0.0f, 0, 0, 1e-3f), CE150_OK, NULL);
  for (int i = 0; i < CE150_PLANT_STATES; i++) CHECK(isfinite(xf[i]), "plant state %d", i);

  /* Q7.24 conversions. */
  int32_t q = 123;
  EXPECT(ce150_q24_from_f64(NAN, &q), CE150_ERR_NON_FINITE, NULL);
  CHECK(q == 123, "q changed by a refused conversion");
  EXPECT(ce150_q24_from_f32(-0.5f, &q), CE150_OK, NULL);
  CHECK(q == -(1 << 23) && ce150_q24_to_f32(q) == -0.5f, "q = %d", (int)q);

  /* Messages. */
  CHECK(strcmp(ce150_status_message(CE150_OK), "ok") == 0, "ok message");
  CHECK(strcmp(ce150_status_message(-7), "unknown status") == 0, "unknown status message");
}

/* 4. memcpy: a copy of the state steps exactly as the original. */
static void copy_restore(void) {
  ce150_config cfg;
  ce150_f32_controller ctl;
  ce150_f32_state st, saved;
  config(&cfg, "actuator-aware");
  ce150_f32_new(&ctl, sizeof ctl, &cfg, 1e-3, NULL);
  ce150_f32_reset(&ctl, &st, sizeof st, 0.0f, 0.0f, 0.56f, 0.03f);
  ce150_f32_output a, b;
  for (int k = 0; k < 300; k++) ce150_f32_step(&ctl, &st, 0.001f * k, 0, 0.1f, 0.2f, &a);
  memcpy(&saved, &st, sizeof st);
  float first[50];
  for (int k = 0; k < 50; k++) {
    ce150_f32_step(&ctl, &st, 0.3f, 0.01f * k, 0.1f, 0.2f, &a);
    first[k] = a.u1 + a.u2;
  }
  memcpy(&st, &saved, sizeof st);
  int same = 1;
  for (int k = 0; k < 50; k++) {
    ce150_f32_step(&ctl, &st, 0.3f, 0.01f * k, 0.1f, 0.2f, &b);
    same &= memcmp(&first[k], &(float){b.u1 + b.u2}, sizeof(float)) == 0;
  }
  CHECK(same, "a restored state stepped differently");
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s GOLDEN_CSV\n", argv[0]);
    return 2;
  }
  CHECK(ce150_version() == CE150_VERSION, "library %x, header %x", ce150_version(),
        CE150_VERSION);
  golden(argv[1]);
  flavours();
  bad_inputs();
  copy_restore();
  if (failures) {
    fprintf(stderr, "host: %d checks failed\n", failures);
    return 1;
  }
  printf("host: every check passed\n");
  return 0;
}
