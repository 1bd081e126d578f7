#pragma once
// tearlab::contact — the tool of a scenario file: io::ToolParams (tool.* keys, angles in degrees)
// mapped onto contact::ToolSpec (angles in radians) and built with make_tool. One place for the
// mapping, shared by the lattice solver, the FEM and `tearlab render` (which draws the tool).

#include "contact/tool.hpp"
#include "io/scenario.hpp"

namespace tearlab::contact {

/// The ToolSpec of the scenario's [tool] table: shape, sizes, tilt and half angle converted from
/// degrees to radians, start, direction, speed and travel as given.
ToolSpec scenario_tool_spec(const io::Scenario& s);

/// make_tool(scenario_tool_spec(s)).
Tool scenario_tool(const io::Scenario& s);

}  // namespace tearlab::contact
