/*
 * otforce/otforce.h - the whole libotforce C API. Include this, link -lotforce.
 * Conventions: otforce/common.h.
 */
#ifndef OTFORCE_OTFORCE_H
#define OTFORCE_OTFORCE_H

#include "otforce/common.h"
#include "otforce/frames.h"
#include "otforce/physics.h"
#include "otforce/scene.h"
#include "otforce/guidance.h"
#include "otforce/governor.h"
#include "otforce/planner.h"
#include "otforce/metrics.h"
#include "otforce/teleop.h"
#include "otforce/trap.h"
#include "otforce/learning.h"
#include "otforce/calibration.h"
#include "otforce/vision.h"
#include "otforce/session.h"

#endif /* OTFORCE_OTFORCE_H */
