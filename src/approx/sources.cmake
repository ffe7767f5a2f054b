# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# Function approximators (SPEC section 4): skewing, the input map, the Approximator interface,
# the lookup table, the tile coder (explicit instantiations of TileCoder<2, 3, 4, Dynamic>) and
# the CMAC.
set(LARA_AREA_SOURCES skewing.cpp input_map.cpp approximator.cpp lookup_table.cpp tile_coder.cpp cmac.cpp)
list(APPEND LARA_AREA_SOURCES instance_based.cpp case_based.cpp registry.cpp)
