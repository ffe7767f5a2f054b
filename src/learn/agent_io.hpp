// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Payload pieces shared by the agents' save/load (internal to src/learn): the boxes, search
// parameters and random state they store, and the checks that a file's shape matches the
// loading agent's, each failing through BinaryReader::fail with the field's name.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "lara/core/binary_io.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/space.hpp"
#include "lara/learn/one_step_search.hpp"

namespace lara::detail {

/// dim, then low and high.
void write_box(BinaryWriter& out, const BoxSpace& box);
/// Reads a box written by write_box and fails (naming `field`) unless it equals `mine`.
void expect_box(BinaryReader& in, const BoxSpace& mine, const char* field);

/// Fails naming `field` unless the stored double equals `mine` bit for bit.
void expect_f64(BinaryReader& in, double mine, const char* field);
/// Fails naming `field` unless the stored integer equals `mine`.
void expect_i64(BinaryReader& in, std::int64_t mine, const char* field);

/// The fields of ActionSearchParams, in declaration order, under `prefix` ("sarsa.search").
void write_search(BinaryWriter& out, const ActionSearchParams& p);
void expect_search(BinaryReader& in, const ActionSearchParams& mine, const std::string& prefix);

/// The generator's four words, seed and stream.
void write_rng(BinaryWriter& out, const Rng& rng);
/// Reads a state written by write_rng; fails when its words are all zero.
Rng::State read_rng(BinaryReader& in);

/// A u8 that must be 0 or 1.
bool read_flag(BinaryReader& in, const char* field);

/// rows, cols, then the entries column by column.
void write_matrix(BinaryWriter& out, const Eigen::MatrixXd& m);
Eigen::MatrixXd read_matrix(BinaryReader& in, const char* field);

}  // namespace lara::detail
