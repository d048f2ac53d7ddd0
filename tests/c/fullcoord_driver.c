/* Driver for tests/test_fullcoord_sanitizers.py: the generated full-coordinate loop under
 * AddressSanitizer and UBSan -- a batch through the singularity with sampled torques and a
 * log step that does not divide the run (in the lanes: a short group), the same batch as
 * the rig (volts, drive, friction, rotor inertia), a non-finite start, a start the
 * projection cannot settle in one call -- through the loop's two structs. Parameters (21, PARAMETER_ORDER) on stdin; results on stdout. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "physical_fullcoord_loop.c"

#define STEPS 3000L
#define EVERY 7L
#define RUNS 2L
#define NTAU 30L
#define NLOG (STEPS / EVERY + 1 + (STEPS % EVERY != 0))

int main(void)
{
    double p[21], pk[FIVEBAR_PHYSICAL_FULLCOORD_N_EXTENDED];
    static double log_[RUNS * NLOG * 18], cert[RUNS * 4], cross[RUNS * 4], tau[RUNS * NTAU * 2];
    double qt0[RUNS * 4] = {2.0943951023931957, 1.0471975511965976, 0.0, 0.0, 2.0943951023931957, 1.0471975511965976,
                            0.0, 0.0};
    double qtd0[RUNS * 4] = {1.0, -0.5, 0.0, 0.0, 1.0, -0.5, 0.0, 0.0};
    int status[RUNS], k;
    long failed_at[RUNS], n_cross[RUNS], failed;
    /* The call's two structs (the fields: derive/loop_abi.py FULLCOORD_STRUCTS); zero is off. */
    fivebar_physical_fullcoord_sim_config_t cfg = {0};
    fivebar_physical_fullcoord_sim_io_t io = {0};
    for (k = 0; k < 21; ++k)
        if (scanf("%lf", &p[k]) != 1) return 2;
    p[19] = 0.0;
    p[20] = -9.81;
    if (fivebar_physical_fullcoord_extended_parameters(p, pk) != 0) return 3;
    /* Passive angles and rates at (120, 60) deg, (1, -0.5) rad/s in assembly +1, from the test. */
    for (k = 0; k < 4 * RUNS; ++k) {
        if (k % 4 == 2) qt0[k] = PSI12;
        if (k % 4 == 3) qt0[k] = PSI22;
        if (k % 4 == 2) qtd0[k] = DPSI12;
        if (k % 4 == 3) qtd0[k] = DPSI22;
    }
    for (k = 0; k < RUNS * NTAU * 2; ++k) tau[k] = 0.001 * (double)(k % 5);
    cfg.n_runs = RUNS; cfg.lanes = 1; cfg.rig = 0; cfg.dt = 1e-4; cfg.steps = STEPS; cfg.log_every = EVERY;
    cfg.ptol = 1e-13; cfg.vtol = 1e-12; cfg.max_newton = 8; cfg.max_cross = 4;
    io.pk = pk; io.qt0 = qt0; io.qtd0 = qtd0; io.tab = tau; io.n_tab = NTAU; io.hold = 10;
    io.log = log_; io.cert = cert; io.status = status; io.failed_at = failed_at; io.crossings = cross;
    io.n_cross = n_cross;
    failed = fivebar_physical_fullcoord_simulate(&cfg, &io);
    printf("batch failed %ld status %d %d crossings %ld %ld closure %.3g energy %.3g\n", failed, status[0], status[1],
           n_cross[0], n_cross[1], cert[0], cert[2]);
    {
        const double visc[RUNS * 2] = {0.05, 0.09, 0.05, 0.09}, coul[RUNS * 2] = {0.0, 0.0, 0.01, 0.01};
        const double refl[RUNS * 2] = {9.75e-4, 9.75e-4, 9.75e-4, 9.75e-4};
        fivebar_physical_fullcoord_sim_config_t rig = cfg;
        fivebar_physical_fullcoord_sim_io_t rig_io = io;
        for (k = 0; k < RUNS * NTAU * 2; ++k) tau[k] = 0.1 * (double)(k % 5 - 2);
        rig.rig = 1; rig.thesis = 1.0; rig.N = 50.0; rig.ktt = 98.7745; rig.amp_gain = 3.0; rig.amp_limit = 24.0;
        rig.kt = 7.67e-3; rig.R = 2.6;
        rig_io.viscous = visc; rig_io.coulomb = coul; rig_io.reflected = refl;
        failed = fivebar_physical_fullcoord_simulate(&rig, &rig_io);
        printf("rig failed %ld status %d %d closure %.3g energy %.3g\n", failed, status[0], status[1], cert[0], cert[2]);
    }
    qt0[0] = NAN;
    cfg.n_runs = 1; cfg.lanes = 0; cfg.steps = 10; cfg.log_every = 1;
    io.n_tab = 1; io.hold = 1;
    failed = fivebar_physical_fullcoord_simulate(&cfg, &io);
    printf("nan failed %ld status %d at %ld\n", failed, status[0], failed_at[0]);
    qt0[0] = 2.1;  /* 6 mrad off the closure: one projection call cannot settle it */
    cfg.max_newton = 1;
    failed = fivebar_physical_fullcoord_simulate(&cfg, &io);
    printf("settle failed %ld status %d at %ld\n", failed, status[0], failed_at[0]);
    return 0;
}
