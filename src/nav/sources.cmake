# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
set(LARA_AREA_SOURCES motor_schemas.cpp case_perception.cpp navigation_signals.cpp sins.cpp adaptive_schemas.cpp)
