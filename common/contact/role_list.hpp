#pragma once
// The contact law as a list of slots, each the list of its choices. The kernel is instantiated
// once for every combination (RoleTable), and a scene's model picks one at start-up: the choice
// of a slot is the one role whose `chosen` holds for the model's flags. Slot order is the order
// the kernel runs them: the normal force, the damping whose η the others share, then the load
// roles in this order (the order their loads are added).
//
// Adding a role: its formula and policy in one header (see sliding.hpp: kName, chosen,
// kNeedsSlidingLimit, kVectorSpring, vector_spring, apply, the last [[gnu::always_inline]] as the
// kernel's hooks are: contact_kernel.hpp says why), its coefficients derived in
// compose (model.cpp), and one line here. A new choice within a slot (DMT beside JKR and Hertz)
// is one more type in that slot's Choices; a spec names it by its kName (NormalSlot::names()).
#include "contact/damping.hpp"
#include "contact/normal_dmt.hpp"
#include "contact/normal_hertz.hpp"
#include "contact/normal_jkr.hpp"
#include "contact/role_table.hpp"
#include "contact/rolling.hpp"
#include "contact/sliding.hpp"
#include "contact/twisting.hpp"

namespace adh::contact {

using NormalSlot = Choices<roles::Hertz, roles::Jkr, roles::Dmt>;

using ContactRoles = Slots<NormalSlot,              // the normal force
                           OnOff<roles::Damping>,   // η_N (= η_T for the load roles)
                           OnOff<roles::Sliding>,
                           OnOff<roles::Twisting>,
                           OnOff<roles::Rolling>>;


}  // namespace adh::contact
