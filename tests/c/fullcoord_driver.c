/* Driver for tests/test_fullcoord_sanitizers.py: the generated full-coordinate loop under
 * AddressSanitizer and UBSan -- a batch through the singularity with sampled torques and a
 * log step that does not divide the run (in the lanes: a short group), the same batch as
 * the rig (volts, drive, friction, rotor inertia), a non-finite start, a start the
 * projection cannot settle in one call. Parameters (21, PARAMETER_ORDER) on stdin; results on stdout. */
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
    failed = fivebar_physical_fullcoord_simulate(RUNS, 1, 0, pk, qt0, qtd0, tau, NTAU, 10, 1e-4, STEPS, EVERY, 0.0, 0.0,
                                                 1e-13, 1e-12, 8, NULL, NULL, NULL, NULL, log_, cert, status, failed_at,
                                                 cross, 4, n_cross);
    printf("batch failed %ld status %d %d crossings %ld %ld closure %.3g energy %.3g\n", failed, status[0], status[1],
           n_cross[0], n_cross[1], cert[0], cert[2]);
    {
        const double drive[7] = {1.0, 50.0, 98.7745, 3.0, 24.0, 7.67e-3, 2.6};
        const double visc[RUNS * 2] = {0.05, 0.09, 0.05, 0.09}, coul[RUNS * 2] = {0.0, 0.0, 0.01, 0.01};
        const double refl[RUNS * 2] = {9.75e-4, 9.75e-4, 9.75e-4, 9.75e-4};
        for (k = 0; k < RUNS * NTAU * 2; ++k) tau[k] = 0.1 * (double)(k % 5 - 2);
        failed = fivebar_physical_fullcoord_simulate(RUNS, 1, 1, pk, qt0, qtd0, tau, NTAU, 10, 1e-4, STEPS, EVERY, 0.0,
                                                     0.0, 1e-13, 1e-12, 8, drive, visc, coul, refl, log_, cert, status,
                                                     failed_at, cross, 4, n_cross);
        printf("rig failed %ld status %d %d closure %.3g energy %.3g\n", failed, status[0], status[1], cert[0], cert[2]);
    }
    qt0[0] = NAN;
    failed = fivebar_physical_fullcoord_simulate(1, 0, 0, pk, qt0, qtd0, tau, 1, 1, 1e-4, 10, 1, 0.0, 0.0, 1e-13, 1e-12,
                                                 8, NULL, NULL, NULL, NULL, log_, cert, status, failed_at, cross, 4, n_cross);
    printf("nan failed %ld status %d at %ld\n", failed, status[0], failed_at[0]);
    qt0[0] = 2.1;  /* 6 mrad off the closure: one projection call cannot settle it */
    failed = fivebar_physical_fullcoord_simulate(1, 0, 0, pk, qt0, qtd0, tau, 1, 1, 1e-4, 10, 1, 0.0, 0.0, 1e-13, 1e-12,
                                                 1, NULL, NULL, NULL, NULL, log_, cert, status, failed_at, cross, 4, n_cross);
    printf("settle failed %ld status %d at %ld\n", failed, status[0], failed_at[0]);
    return 0;
}
