#include "odometry.h"

void odometry_init(odometry_t *odo)
{
    mecanum_params_default(&odo->params);
    /* the nominal geometry is not singular: this cannot fail */
    (void)mecanum_prepare(&odo->params, &odo->prepared);
    odo->pose[0] = MECANUM_LIT(0.0);
    odo->pose[1] = MECANUM_LIT(0.0);
    odo->pose[2] = MECANUM_LIT(0.0);
    odo->ticks = 0UL;
    odo->rejected = 0UL;
}

int odometry_set_params(odometry_t *odo, const mecanum_params_t *params)
{
    mecanum_prepared_t prepared;
    const int status = mecanum_prepare(params, &prepared);
    if (status == MECANUM_OK) {
        odo->params = *params;
        odo->prepared = prepared;
    }
    return status;
}

int odometry_tick(odometry_t *odo, const MECANUM_REAL wheel_rad_s[MECANUM_N_WHEEL_SPEEDS],
                  MECANUM_REAL dt)
{
    MECANUM_REAL u[MECANUM_N_INPUTS];
    int i;
    int status;
    /* the generated model takes tangential wheel speeds r * phidot (m/s) */
    for (i = 0; i < MECANUM_N_WHEEL_SPEEDS; ++i) {
        u[i] = odo->params.r * wheel_rad_s[i];
    }
    status = mecanum_euler_step_prepared(&odo->prepared, odo->pose, u, dt);
    if (status == MECANUM_OK) {
        odo->ticks++;
    } else {
        odo->rejected++;
    }
    return status;
}
