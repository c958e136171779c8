/*
 * otforce/governor.h - the stage speed governor (physics.md section 4).
 *
 * Whatever the stylus does, the stage is never commanded faster than max_speed_um_s (in the
 * sample frame, where escape is decided: physics.md sections 4 and 6) and never outside its
 * travel. Each step moves the commanded position toward the target by at most
 * max_speed_um_s * dt, with dt capped at max_dt_s so that a late tick moves the stage no
 * further than a tick on time could. Every limit that acted is reported in flags.
 *
 * Thread safety: one handle per thread.
 */
#ifndef OTFORCE_GOVERNOR_H
#define OTFORCE_GOVERNOR_H

#include "otforce/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Bits of the flags otf_governor_step() reports. */
typedef enum otf_governor_flag {
    OTF_GOVERNOR_SPEED_LIMITED = 1,  /* the step was shortened to max_speed_um_s * dt */
    OTF_GOVERNOR_TRAVEL_CLAMPED = 2, /* the target lay outside the travel and was clamped */
    OTF_GOVERNOR_DT_CLAMPED = 4      /* dt exceeded max_dt_s (a late tick) */
} otf_governor_flag;

typedef struct otf_governor_options {
    uint32_t struct_size;
    double max_speed_um_s;    /* default 33.92: 80 % of the paper's 42.4, the escape speed at
                                 h/r = 1.1 (paper 5), so a thermal kick at full speed does not
                                 free the bead (physics.md section 4) */
    double travel_min_um[3];  /* default 0, 0, 0 */
    double travel_max_um[3];  /* default 80, 80, 80 (use the travel the stage reports) */
    double max_dt_s;          /* default 0.01 */
} otf_governor_options;

typedef struct otf_governor otf_governor;

OTF_API int otf_governor_options_init(otf_governor_options *opts, uint32_t struct_size);

/* A governor whose commanded position starts at start_um, which must lie in the travel. */
OTF_API int otf_governor_new(otf_governor **out, const double start_um[3],
                             const otf_governor_options *opts);
OTF_API void otf_governor_free(otf_governor *governor);

/* One step toward target_um over dt_s seconds (dt_s >= 0): writes the new stage command
 * (3 values, um) and the otf_governor_flag bits that acted. */
OTF_API int otf_governor_step(double *out_stage_um, uint32_t *out_flags, otf_governor *governor,
                              const double target_um[3], double dt_s);

/* Sets the commanded position, e.g. to where the stage reports it is. */
OTF_API int otf_governor_reset(otf_governor *governor, const double position_um[3]);

/* The commanded position (3 values, um). */
OTF_API int otf_governor_position(double *out_um, const otf_governor *governor);

OTF_API int otf_governor_last_error_copy(char *buf, size_t buf_len,
                                         const otf_governor *governor);

#ifdef __cplusplus
}
#endif

#endif /* OTFORCE_GOVERNOR_H */
