// What the flat ticks of otforce/teleop.h and otforce/session.h share: the six xyz vectors
// of a tick's output, written at offsets 0, 3, ... 15 of the caller's array.
#pragma once

#include <cstring>

#include "otforce/session.h"
#include "otforce/teleop.h"

namespace otf::capi {

static_assert(OTF_TELEOP_FLAT_FORCE == 0 && OTF_TELEOP_FLAT_STAGE_TARGET == 3 &&
                  OTF_TELEOP_FLAT_TRAPPED == 6 && OTF_TELEOP_FLAT_FIELD == 9 &&
                  OTF_TELEOP_FLAT_FIXTURE == 12 && OTF_TELEOP_FLAT_DRAG == 15,
              "otf_teleop_flat offsets");
static_assert(OTF_SESSION_FLAT_FORCE == 0 && OTF_SESSION_FLAT_STAGE_TARGET == 3 &&
                  OTF_SESSION_FLAT_TRAPPED == 6 && OTF_SESSION_FLAT_FIELD == 9 &&
                  OTF_SESSION_FLAT_FIXTURE == 12 && OTF_SESSION_FLAT_DRAG == 15,
              "otf_session_flat offsets");

// `out` is an otf_teleop_output or an otf_session_output.
template <class Output>
void put_tick_vectors(double* out_values, const Output& out) {
    const double* xyz[6] = {out.force_N, out.stage_target_um, out.trapped_um,
                            out.field_N, out.fixture_N,       out.drag_N};
    for (int k = 0; k < 6; ++k) std::memcpy(out_values + 3 * k, xyz[k], 3 * sizeof(double));
}

}  // namespace otf::capi
