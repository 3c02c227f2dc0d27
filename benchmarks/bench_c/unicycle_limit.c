/* unicycle_limit.c -- the compiled-limit baseline of `geosmc bench`: a plain C program driving the three unicycle
 * FMUs (Lemniscate -> UnicycleSMC <-> Unicycle) through the FMI 2.0 Co-Simulation API, with the connections and the
 * Gauss-Seidel order of geosmc's master written out by hand:
 *
 *   at t_k = k*h:  get the plant's outputs; get the reference's outputs; set the controller's inputs; get the
 *                  controller's outputs; set the plant's input (tau); record every `stride` points;
 *                  doStep(t_k, h) on reference, controller, plant.  Plus the final evaluation and record at t_end.
 *
 * The bench (geosmc/scenarios/bench.py) compiles this file and writes its configuration from the model
 * descriptions (this program parses no XML): one line per item,
 *
 *   fmu <index 0|1|2> <instance name> <path of the shared library> <GUID>     (0 reference, 1 controller, 2 plant)
 *   param <fmu> <value reference> <value>                                     (Real parameters, %.17g)
 *   out <fmu> <value reference>          (every Real output, FMU by FMU in the order 0, 1, 2: the record layout)
 *   conn <index of the source in the record> <destination fmu> <destination value reference>
 *   run <t_end> <h> <stride> <runs>
 *
 * Usage: unicycle_limit CONFIG [RECORD_FILE].  Run 1 instantiates; runs 2.. reuse the instances (fmi2Reset, the
 * parameters again, initialization).  Prints one line per run: "run <i> setup_s <s> loop_s <s> setup_cpu_s <s>
 * loop_cpu_s <s> steps <n> rows <n>" (wall and process CPU times);
 * the last run's record (per row: t, then every output) goes to RECORD_FILE as raw doubles.  Exit status 1 on any
 * error, with a message on stderr.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef int fmi2Boolean;
typedef void (*fmi2Logger)(void *env, const char *instance, fmi2Status status, const char *category,
                           const char *message, ...);
typedef struct {
    fmi2Logger logger;
    void *(*allocateMemory)(size_t n, size_t size);
    void (*freeMemory)(void *p);
    void (*stepFinished)(void *env, fmi2Status status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*InstantiateFn)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *,
                                       fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstanceFn)(fmi2Component);
typedef fmi2Status (*SetupExperimentFn)(fmi2Component, fmi2Boolean, double, double, fmi2Boolean, double);
typedef fmi2Status (*ComponentFn)(fmi2Component);
typedef fmi2Status (*GetRealFn)(fmi2Component, const fmi2ValueReference *, size_t, double *);
typedef fmi2Status (*SetRealFn)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
typedef fmi2Status (*DoStepFn)(fmi2Component, double, double, fmi2Boolean);

#define MAXV 256
#define REF 0
#define CTL 1
#define PLANT 2

typedef struct {
    char name[128], lib[4096], guid[128];
    void *dl;
    fmi2Component c;
    InstantiateFn instantiate;
    FreeInstanceFn freeInstance;
    SetupExperimentFn setupExperiment;
    ComponentFn enterInit, exitInit, reset, terminate;
    GetRealFn getReal;
    SetRealFn setReal;
    DoStepFn doStep;
    fmi2ValueReference pvr[MAXV];
    double pval[MAXV];
    int np;
    fmi2ValueReference ovr[MAXV];   /* outputs, read into V[off .. off+no) */
    int no, off;
    fmi2ValueReference ivr[MAXV];   /* connected inputs, set from V[isrc[i]] */
    int isrc[MAXV], ni;
    double ibuf[MAXV];
} Fmu;

static Fmu F[3];

static void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "unicycle_limit: ");
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n");
    va_end(ap);
    exit(1);
}

static void logger(void *env, const char *instance, fmi2Status status, const char *category, const char *message,
                   ...) {
    (void)env;
    fprintf(stderr, "[%s] %d %s: %s\n", instance ? instance : "?", status, category ? category : "", message);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu_now(void) { /* CPU time of this process: robust to other load on the machine */
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void *sym(Fmu *f, const char *name) {
    void *p = dlsym(f->dl, name);
    if (!p) die("%s: no symbol %s", f->name, name);
    return p;
}

#define CHECK(call, f, what) do { if ((call) > 1) die("%s: %s failed", (f)->name, (what)); } while (0)

static void parameters_and_init(Fmu *f) {
    CHECK(f->setupExperiment(f->c, 0, 0.0, 0.0, 0, 0.0), f, "fmi2SetupExperiment");
    if (f->np) CHECK(f->setReal(f->c, f->pvr, (size_t)f->np, f->pval), f, "fmi2SetReal (parameters)");
    CHECK(f->enterInit(f->c), f, "fmi2EnterInitializationMode");
    CHECK(f->exitInit(f->c), f, "fmi2ExitInitializationMode");
}

static void get(Fmu *f, double *V) {
    if (f->no) CHECK(f->getReal(f->c, f->ovr, (size_t)f->no, V + f->off), f, "fmi2GetReal");
}

static void set(Fmu *f, const double *V) {
    int i;
    if (!f->ni) return;
    for (i = 0; i < f->ni; i++) f->ibuf[i] = V[f->isrc[i]];
    CHECK(f->setReal(f->c, f->ivr, (size_t)f->ni, f->ibuf), f, "fmi2SetReal");
}

/* the Gauss-Seidel evaluation at one communication point */
static void evaluate(double *V) {
    get(&F[PLANT], V);
    get(&F[REF], V);
    set(&F[CTL], V);
    get(&F[CTL], V);
    set(&F[PLANT], V);
}

int main(int argc, char **argv) {
    static fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    char line[8192];
    double t_end = 0.0, h = 0.0, V[3 * MAXV];
    long stride = 1, runs = 1, n_steps, n_rec, k, j = 0, r;
    int i, nV = 0, nfmu = 0;
    double *rec = NULL;
    FILE *fp;
    if (argc < 2) die("usage: unicycle_limit CONFIG [RECORD_FILE]");
    fp = fopen(argv[1], "r");
    if (!fp) die("cannot open %s", argv[1]);
    while (fgets(line, sizeof line, fp)) {
        int a, b, c;
        double x;
        char name[128], lib[4096], guid[128];
        if (sscanf(line, "fmu %d %127s %4095s %127s", &a, name, lib, guid) == 4) {
            if (a < 0 || a > 2) die("fmu index %d", a);
            strcpy(F[a].name, name); strcpy(F[a].lib, lib); strcpy(F[a].guid, guid);
            nfmu++;
        } else if (sscanf(line, "param %d %d %lg", &a, &b, &x) == 3) {
            if (a < 0 || a > 2 || F[a].np >= MAXV) die("bad param line: %s", line);
            F[a].pvr[F[a].np] = (fmi2ValueReference)b; F[a].pval[F[a].np++] = x;
        } else if (sscanf(line, "out %d %d", &a, &b) == 2) {
            if (a < 0 || a > 2 || F[a].no >= MAXV) die("bad out line: %s", line);
            if (F[a].no == 0) F[a].off = nV;
            F[a].ovr[F[a].no++] = (fmi2ValueReference)b;
            nV++;
        } else if (sscanf(line, "conn %d %d %d", &a, &b, &c) == 3) {
            if (b < 0 || b > 2 || F[b].ni >= MAXV) die("bad conn line: %s", line);
            F[b].isrc[F[b].ni] = a; F[b].ivr[F[b].ni++] = (fmi2ValueReference)c;
        } else if (sscanf(line, "run %lg %lg %ld %ld", &t_end, &h, &stride, &runs) == 4) {
        } else if (line[0] != '#' && line[0] != '\n') {
            die("cannot parse: %s", line);
        }
    }
    fclose(fp);
    if (nfmu != 3 || h <= 0.0 || stride < 1 || runs < 1) die("incomplete configuration");
    n_steps = (long)(t_end / h + 0.5);
    n_rec = n_steps / stride + (n_steps % stride ? 1 : 0) + 1;
    rec = (double *)malloc(sizeof(double) * (size_t)n_rec * (size_t)(nV + 1));
    if (!rec) die("out of memory");
    for (r = 1; r <= runs; r++) {
        double t0 = now(), c0 = cpu_now(), t1, t2, c1, c2;
        for (i = 0; i < 3; i++) {
            Fmu *f = &F[i];
            if (r == 1) {
                f->dl = dlopen(f->lib, RTLD_NOW | RTLD_LOCAL);
                if (!f->dl) die("dlopen %s: %s", f->lib, dlerror());
                f->instantiate = (InstantiateFn)sym(f, "fmi2Instantiate");
                f->freeInstance = (FreeInstanceFn)sym(f, "fmi2FreeInstance");
                f->setupExperiment = (SetupExperimentFn)sym(f, "fmi2SetupExperiment");
                f->enterInit = (ComponentFn)sym(f, "fmi2EnterInitializationMode");
                f->exitInit = (ComponentFn)sym(f, "fmi2ExitInitializationMode");
                f->reset = (ComponentFn)sym(f, "fmi2Reset");
                f->terminate = (ComponentFn)sym(f, "fmi2Terminate");
                f->getReal = (GetRealFn)sym(f, "fmi2GetReal");
                f->setReal = (SetRealFn)sym(f, "fmi2SetReal");
                f->doStep = (DoStepFn)sym(f, "fmi2DoStep");
                f->c = f->instantiate(f->name, 1 /* fmi2CoSimulation */, f->guid, "", &cb, 0, 0);
                if (!f->c) die("%s: fmi2Instantiate failed", f->name);
            } else {
                CHECK(f->reset(f->c), f, "fmi2Reset");
            }
            parameters_and_init(f);
        }
        t1 = now();
        c1 = cpu_now();
        j = 0;
        for (k = 0; k < n_steps; k++) {
            double t = (double)k * h;
            evaluate(V);
            if (k % stride == 0) {
                rec[j * (nV + 1)] = t;
                memcpy(rec + j * (nV + 1) + 1, V, sizeof(double) * (size_t)nV);
                j++;
            }
            for (i = 0; i < 3; i++) CHECK(F[i].doStep(F[i].c, t, h, 1), &F[i], "fmi2DoStep");
        }
        evaluate(V);
        rec[j * (nV + 1)] = (double)n_steps * h;
        memcpy(rec + j * (nV + 1) + 1, V, sizeof(double) * (size_t)nV);
        j++;
        t2 = now();
        c2 = cpu_now();
        printf("run %ld setup_s %.9f loop_s %.9f setup_cpu_s %.9f loop_cpu_s %.9f steps %ld rows %ld\n", r, t1 - t0,
               t2 - t1, c1 - c0, c2 - c1, n_steps, j);
    }
    if (argc > 2) {
        fp = fopen(argv[2], "wb");
        if (!fp || fwrite(rec, sizeof(double) * (size_t)(nV + 1), (size_t)j, fp) != (size_t)j)
            die("cannot write %s", argv[2]);
        fclose(fp);
    }
    for (i = 0; i < 3; i++) {
        F[i].terminate(F[i].c);
        F[i].freeInstance(F[i].c);
    }
    free(rec);
    return 0;
}
