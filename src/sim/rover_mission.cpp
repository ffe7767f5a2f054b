// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The rover world's mission: the rock is picked up at the site that holds it and delivered at
// the base, both through the rover's contacts with the sensor regions.
#include "rover_world_impl.hpp"

namespace lara {

void RoverWorld::Impl::check_sensors() {
  for (b2ContactEdge* edge = rover->GetContactList(); edge; edge = edge->next) {
    b2Contact* contact = edge->contact;
    if (!contact->IsTouching()) continue;
    const b2Fixture* other = contact->GetFixtureA() == rover_fixture ? contact->GetFixtureB()
                                                                     : contact->GetFixtureA();
    const detail::Tag kind = detail::tag_kind(other);
    if (kind == detail::Tag::Site && rock == RockState::OnSite &&
        detail::tag_index(other) == rock_site)
      rock = RockState::Carried;
    else if (kind == detail::Tag::Base && rock == RockState::Carried)
      rock = RockState::Delivered;
  }
}

}  // namespace lara
