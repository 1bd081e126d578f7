#include "contact/scenario_tool.hpp"

#include <cmath>

namespace tearlab::contact {

ToolSpec scenario_tool_spec(const io::Scenario& s) {
  ToolSpec ts;
  ts.shape = s.tool.shape;
  ts.diameter = s.tool.diameter;
  ts.blade_width = s.tool.blade_width;
  ts.blade_thickness = s.tool.blade_thickness;
  ts.tilt_rad = s.tool.tilt_deg * M_PI / 180.0;
  ts.half_angle_rad = s.tool.half_angle_deg * M_PI / 180.0;
  ts.tip_radius = s.tool.tip_radius;
  ts.height = s.tool.height;
  ts.start = Eigen::Vector3d(s.tool.start[0], s.tool.start[1], s.tool.start[2]);
  ts.direction = Eigen::Vector3d(s.tool.direction[0], s.tool.direction[1], s.tool.direction[2]);
  ts.speed = s.tool.speed;
  ts.travel = s.tool.travel;
  return ts;
}

Tool scenario_tool(const io::Scenario& s) { return make_tool(scenario_tool_spec(s)); }

}  // namespace tearlab::contact
