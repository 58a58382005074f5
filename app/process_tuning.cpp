#include "process_tuning.hpp"

#include <cstdlib>
#include <sys/prctl.h>

namespace sph::app {

void tuneForOutputs(const OutputPlan& plan, bool beside_solver) {
    if (beside_solver)
        setenv("LP_NUM_THREADS", "0", 0);
    if (plan.frame_interval > 0 && plan.movie)
        prctl(PR_SET_THP_DISABLE, 1, 0, 0, 0);
}

} // namespace sph::app
