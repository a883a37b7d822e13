/* Host demo: 2 s of ticks at 100 Hz, first straight ahead, then strafing left. */
#include <stdio.h>

#include "odometry.h"

int main(void)
{
    odometry_t odo;
    const MECANUM_REAL dt = MECANUM_LIT(0.01);
    /* 1 m/s forward: every wheel at v / r rad/s */
    const MECANUM_REAL forward = MECANUM_LIT(1.0) / MECANUM_LIT(0.0895);
    const MECANUM_REAL ahead[4] = {forward, forward, forward, forward};
    /* 0.5 m/s to the left: FL -, FR +, RL +, RR - */
    const MECANUM_REAL half = MECANUM_LIT(0.5) / MECANUM_LIT(0.0895);
    const MECANUM_REAL left[4] = {-half, half, half, -half};
    int tick;

    odometry_init(&odo);
    for (tick = 0; tick < 100; ++tick) {
        odometry_tick(&odo, ahead, dt);
    }
    for (tick = 0; tick < 100; ++tick) {
        odometry_tick(&odo, left, dt);
    }
    printf("pose %.6f %.6f %.6f ticks %lu rejected %lu\n", (double)odo.pose[0],
           (double)odo.pose[1], (double)odo.pose[2], odo.ticks, odo.rejected);
    return odo.rejected == 0UL ? 0 : 1;
}
