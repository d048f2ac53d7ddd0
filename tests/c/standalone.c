/* A C program using only the generated header and source: no Python in the loop.
 * Prints tool position, reduced inertia and forward dynamics for the states given on
 * stdin (psi11 psi21 dpsi11 dpsi21 tau11 tau21 per line), one output line per state:
 *   status x y M00 M01 M10 M11 qdd1 qdd2
 */
#include <stdio.h>

#include "physical_model.h"

int main(void)
{
    static const double p[FIVEBAR_PHYSICAL_N_PARAMS] = FIVEBAR_PHYSICAL_DEFAULT_PARAMETERS;
    double q[2], qd[2], tau[2];
    while (scanf("%lf %lf %lf %lf %lf %lf", &q[0], &q[1], &qd[0], &qd[1], &tau[0], &tau[1]) == 6) {
        double x[2] = {0.0, 0.0}, m[4] = {0.0, 0.0, 0.0, 0.0}, qdd[2] = {0.0, 0.0};
        int s = fivebar_physical_tool_position(q, p, 1.0, x);
        if (s == FIVEBAR_STATUS_OK) s = fivebar_physical_reduced_inertia(q, p, 1.0, 1e-4, m);
        if (s == FIVEBAR_STATUS_OK) s = fivebar_physical_forward_dynamics(q, qd, tau, p, 1.0, 1e-4, qdd);
        printf("%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", s, x[0], x[1], m[0], m[1], m[2], m[3], qdd[0], qdd[1]);
    }
    return 0;
}
