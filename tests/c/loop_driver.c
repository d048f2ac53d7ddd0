/* The generated closed loop under the sanitizers: the scalar and lane rig loops (PID,
 * PD + gravity, computed torque; sticking, stops, a runaway into the stop), the ideal loop
 * with its step guard (including a run that fails), and the lane forward dynamics with
 * hostile states. Reads the 21 physical parameters from stdin; prints one checksum line
 * per experiment (the test compares them with the Python runtime's numbers). */
#include <stdio.h>

#include "physical_loop.c"

#define B 11          /* not a multiple of the lanes: the last group is padded */
#define N_SAMPLES 300

int main(void)
{
    double pp[FIVEBAR_PHYSICAL_N_PARAMS], p[FIVEBAR_PHYSICAL_N_EXTENDED];
    static double q[2 * B], qd[2 * B], q_safe[2 * B], volts[2 * B], visc[2 * B], coul[2 * B], stic[2 * B];
    static double refl[2 * B], zero[2 * B], kp[2 * B], ki[2 * B], kd[2 * B], cref[2 * B], sp[2 * B];
    static double q_log[(N_SAMPLES + 1) * B * 2], qd_log[(N_SAMPLES + 1) * B * 2], u_log[(N_SAMPLES + 1) * B * 2];
    static int stuck[2 * B], status[B];
    static long hits[B], failed_at[B], last_row[B];
    int k, ctrl, lanes;
    for (k = 0; k < FIVEBAR_PHYSICAL_N_PARAMS; ++k)
        if (scanf("%lf", &pp[k]) != 1) return 2;
    if (fivebar_physical_extended_parameters(pp, p) != FIVEBAR_STATUS_OK) return 3;
    for (ctrl = 0; ctrl < 3; ++ctrl) {
        for (lanes = 0; lanes < 2; ++lanes) {
            double sum = 0.0;
            if (ctrl != 0 && lanes) continue;  /* the lanes run the PID only */
            for (k = 0; k < B; ++k) {
                q[2 * k] = 2.6179938779914944 - 0.01 * k; q[2 * k + 1] = 0.5235987755982988 + 0.01 * k;
                qd[2 * k] = qd[2 * k + 1] = 0.0;
                q_safe[2 * k] = q[2 * k]; q_safe[2 * k + 1] = q[2 * k + 1];
                zero[2 * k] = q[2 * k]; zero[2 * k + 1] = q[2 * k + 1];
                volts[2 * k] = volts[2 * k + 1] = 0.0;
                visc[2 * k] = 0.05; visc[2 * k + 1] = 0.09;
                coul[2 * k] = 1.0; coul[2 * k + 1] = 1.1;
                stic[2 * k] = 1.2; stic[2 * k + 1] = 1.3;
                refl[2 * k] = refl[2 * k + 1] = 2500 * 3.9e-7;
                cref[2 * k] = cref[2 * k + 1] = 0.0;
                stuck[2 * k] = stuck[2 * k + 1] = 0;
                hits[k] = 0;
                kp[2 * k] = ctrl == 0 ? 1.7 : 400.0; kp[2 * k + 1] = ctrl == 0 ? 2.3 : 400.0;
                ki[2 * k] = ki[2 * k + 1] = ctrl == 0 ? 0.1 : 0.0;
                kd[2 * k] = kd[2 * k + 1] = ctrl == 0 ? 0.1 : 40.0;
                /* The last run is driven far away: it meets the stop. */
                sp[2 * k] = k == B - 1 ? -3.0 : 2.1; sp[2 * k + 1] = k == B - 1 ? 3.0 : 1.0;
            }
            {
                /* The loop's interface structs (generated from derive/loop_abi.py). */
                fivebar_physical_rig_config_t cfg = {0};
                fivebar_physical_rig_io_t io = {0};
                fivebar_physical_controller_t ctl = {0};
                fivebar_physical_run_log_t record = {0};
                cfg.p = p; cfg.assembly = 1.0; cfg.stop_margin = 0.05; cfg.drive = ctrl == 2 ? 1 : 0; cfg.N = 50.0;
                cfg.ktt = 98.7745; cfg.amp_gain = 3.0; cfg.amp_limit = 24.0; cfg.kt = 7.67e-3; cfg.R = 2.2728;
                cfg.rest_rate = 1e-3; cfg.has_limits = 0; cfg.sample_rate = 1000.0; cfg.substeps = 10;
                cfg.dac_lsb = 20.0 / 4096; cfg.dac_code_lo = -2048.0; cfg.dac_code_hi = 2047.0; cfg.cpr = 4096.0;
                io.q = q; io.qd = qd; io.q_safe = q_safe; io.volts = volts; io.viscous = visc; io.coulomb = coul;
                io.stiction = stic; io.reflected = refl; io.zero = zero; io.stuck = stuck; io.stop_hits = hits;
                ctl.ctrl = ctrl; ctl.kp = kp; ctl.ki = ki; ctl.kd = kd;
                ctl.alpha = 1.0 - exp(-2 * 3.141592653589793 * 200 * 1e-3); ctl.c_ktt = 98.7745; ctl.c_N = 50.0;
                ctl.v_limit = 10.0; ctl.ctrl_reflected = cref; ctl.singular_tol = 1e-4;
                ctl.velocity_alpha = 1.0 - exp(-2 * 3.141592653589793 * 50 * 1e-3);
                record.n = N_SAMPLES; record.n_sp = 1; record.log_every = 1; record.n_log = N_SAMPLES + 1; record.sp = sp; record.q_log = q_log; record.qd_log = qd_log;
                record.u_log = u_log; record.status = status; record.failed_at = failed_at;
                (lanes ? fivebar_physical_rig_run_lanes : fivebar_physical_rig_run)(B, &cfg, &io, &ctl, &record);
            }
            for (k = 0; k < 2 * B; ++k) sum += q[k];
            printf("rig ctrl %d lanes %d sum %.12f hits %ld status %d\n", ctrl, lanes, sum, hits[B - 1], status[0]);
        }
    }
    {
        /* The ideal loop: Table 13 at 0.1 ms (ok) and at 1 ms (the step guard stops it). */
        double q0[2 * B], v0[2 * B], s2[2 * B], g0[2 * B], g1[2 * B], g2[2 * B], t0[2 * B];
        static double ql[(N_SAMPLES + 1) * B * 2], vl[(N_SAMPLES + 1) * B * 2], tl[(N_SAMPLES + 1) * B * 2];
        double dts[2] = {1e-4, 1e-3};
        int d;
        for (k = 0; k < B; ++k) {
            q0[2 * k] = 2.6179938779914944; q0[2 * k + 1] = 0.5235987755982988;
            v0[2 * k] = v0[2 * k + 1] = 0.0;
            s2[2 * k] = 2.3282; s2[2 * k + 1] = 0.7278;
            g0[2 * k] = 1.7; g0[2 * k + 1] = 2.3; g1[2 * k] = g1[2 * k + 1] = 0.1; g2[2 * k] = g2[2 * k + 1] = 0.1;
            t0[2 * k] = t0[2 * k + 1] = 0.0;
        }
        for (d = 0; d < 2; ++d) {
            fivebar_physical_ideal_config_t cfg = {0};
            fivebar_physical_ideal_io_t io = {0};
            long failed;
            cfg.p = p; cfg.assembly = 1.0; cfg.tol = 1e-4; cfg.gravity_on = 0; cfg.ideal = 1; cfg.N = 50.0;
            cfg.dt = dts[d]; cfg.steps = N_SAMPLES; cfg.log_every = 1; cfg.n_log = N_SAMPLES + 1; cfg.guard = 1;
            cfg.energy_atol = 1e-12; cfg.energy_rtol = 1e-2;
            io.q0 = q0; io.qd0 = v0; io.sp = s2; io.kp = g0; io.ki = g1; io.kd = g2; io.tau0 = t0;
            io.q_log = ql; io.qd_log = vl; io.tau_log = tl; io.status = status; io.failed_at = failed_at;
            io.last_row = last_row;
            failed = fivebar_physical_ideal_run(B, &cfg, &io);
            printf("ideal dt %g failed %ld status %d\n", dts[d], failed, status[0]);
        }
    }
    {
        /* Lane forward dynamics on hostile states (NaN, inf, outside the workspace). */
        double qq[2 * B], vv[2 * B], tt[2 * B], out[2 * B];
        for (k = 0; k < B; ++k) {
            qq[2 * k] = 2.0 + 0.01 * k; qq[2 * k + 1] = 1.0; vv[2 * k] = vv[2 * k + 1] = 0.1; tt[2 * k] = tt[2 * k + 1] = 0.0;
        }
        qq[2] = NAN; vv[5] = INFINITY; qq[6] = 3.14159; qq[7] = 0.0; vv[9] = 1e200;
        fivebar_physical_forward_dynamics_lanes(B, qq, vv, tt, p, 1.0, 1e-4, out, status);
        printf("fd");
        for (k = 0; k < B; ++k) printf(" %d", status[k]);
        printf("\n");
    }
    return 0;
}
