// The numeric fallback's model type: the tree runtime (numeric/mbgen/dynamics/tree/) at the
// folder's scalar and capacity MBGEN_NUMERIC_CAPACITY. The C API of mbgen_numeric.h holds one
// for profiling and checks; the controller's registry model (mbgen_registry.hpp) runs any tree
// of this type, built from a descriptor at a reconfiguration (mbgen_fw_reconfigure). C++11,
// no heap, no exceptions.
#ifndef MBGEN_NUMERIC_TREE_HPP
#define MBGEN_NUMERIC_TREE_HPP

#include "mbgen_numeric.h"
#include "mbgen/dynamics/tree/numeric_tree.hpp"

namespace mbgen_numeric {

typedef mbgen::tree::NumericTree<mbgen_numeric_scalar, MBGEN_NUMERIC_CAPACITY> Tree;

}  // namespace mbgen_numeric

#endif  // MBGEN_NUMERIC_TREE_HPP
