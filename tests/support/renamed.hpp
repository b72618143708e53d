// A model with one module renamed, for tests of names the readers refuse (a control character)
// but a model built in code may still carry: the exporters and emitters must cope with any.
#pragma once

#include "mbgen/topology/resolved_model.hpp"

#include <string>

namespace mbgen::testing {

/// `model` with module (and joint) `from` renamed `to`, parents' references included.
inline ResolvedModel with_module_renamed(ResolvedModel model, const std::string& from,
                                         const std::string& to) {
  for (ModuleInfo& m : model.modules) {
    if (m.id == from) m.id = to;
    if (m.parent == from) m.parent = to;
  }
  for (ResolvedJoint& j : model.joints)
    if (j.name == from) j.name = to;
  return model;
}

}  // namespace mbgen::testing
