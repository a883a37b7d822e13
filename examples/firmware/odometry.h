/* Wheel odometry for the mecanum robot, on top of the generated header mecanum.h.
 *
 * Call odometry_tick() from the control loop at a fixed rate with the encoder speeds; it
 * integrates the pose with the generated explicit Euler step (q += dt * R(theta) J# u) on
 * the prepared values: J# of the (misaligned) geometry is computed once, in odometry_init()
 * or odometry_set_params(), not every tick.
 * Single precision, as on a Cortex-M4F: build with -DMECANUM_REAL=float.
 */
#ifndef ODOMETRY_H
#define ODOMETRY_H

#include "mecanum.h"

typedef struct {
    mecanum_params_t params;     /* geometry, calibrated misalignments included */
    mecanum_prepared_t prepared; /* what depends only on params (mecanum_prepare) */
    MECANUM_REAL pose[3];        /* x [m], y [m], theta [rad], world frame */
    unsigned long ticks;     /* successful updates */
    unsigned long rejected;  /* updates refused by the model (singular input) */
} odometry_t;

/* Nominal geometry, pose at the origin. */
void odometry_init(odometry_t *odo);

/* New geometry (e.g. a calibration): MECANUM_OK, or MECANUM_ERR_SINGULAR and the previous
 * geometry kept. */
int odometry_set_params(odometry_t *odo, const mecanum_params_t *params);

/* One control-loop tick: encoder wheel speeds in rad/s (order FL, FR, RL, RR), dt in s. */
int odometry_tick(odometry_t *odo, const MECANUM_REAL wheel_rad_s[MECANUM_N_WHEEL_SPEEDS],
                  MECANUM_REAL dt);

#endif /* ODOMETRY_H */
