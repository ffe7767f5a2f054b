// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The library's instantiations of the case memory (see the extern declarations in
// lara/memory/case_memory.hpp).
#include "lara/memory/case_memory-inl.hpp"

namespace lara {

template class CaseMemory<2>;
template class CaseMemory<3>;
template class CaseMemory<6>;
template class CaseMemory<Eigen::Dynamic>;

}  // namespace lara
