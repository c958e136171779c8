/*
 * otforce/drivers.h - the whole libotforce_drivers C API. Include this, link
 * -lotforce_drivers -lotforce. Conventions: otforce/common.h and otforce/device.h.
 */
#ifndef OTFORCE_DRIVERS_H
#define OTFORCE_DRIVERS_H

#include "otforce/camera.h"
#include "otforce/detector.h"
#include "otforce/device.h"
#include "otforce/haptic.h"
#include "otforce/sim.h"
#include "otforce/stage.h"

#endif /* OTFORCE_DRIVERS_H */
