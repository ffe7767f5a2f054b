# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
set(LARA_AREA_SOURCES motor_schemas.cpp)
