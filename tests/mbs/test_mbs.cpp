// Verification of the multibody engine (src/mbs): closed-form checks.
#include "mbs/integrator.hpp"
#include "mbs/model.hpp"

#include <gtest/gtest.h>

using namespace railcosim::mbs;

TEST(MbsSmoke, FreeBodyHasSixDof) {
    MbModel m;
    m.add_body(Body{});
    EXPECT_EQ(m.dof(m.initial_state()), 6);
}
