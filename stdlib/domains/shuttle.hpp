#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// Chrisman's space-shuttle docking problem (Chrisman, "Reinforcement learning with perceptual
/// aliasing", AAAI-92; the values Chrisman sent to Littman, as in shuttle.95.POMDP):
/// 8 states / 3 actions / 5 observations, γ = 0.95.
///
/// Two space stations; docking at the least recently visited one (LRV) swaps the labels, so the
/// task is to shuttle back and forth. States (the file numbers them 0..7):
///   docked-lrv, front-mrv (just outside MRV, facing it), space-facing-lrv, back-lrv (just
///   outside LRV, back to it), back-mrv, space-facing-mrv, front-lrv, docked-mrv.
/// Actions turn-around / go-forward / backup; backing up is the noisy one (Chrisman's table,
/// transcribed in shuttle.cpp). Observations see-lrv, see-mrv, docked-in-mrv, see-nothing,
/// docked-in-lrv; the same for every action.
/// Rewards, as the file gives them per (s, a, s') and reduced to R(s, a) by expectation:
/// −3 for go-forward into the MRV station from front-mrv, −3 for go-forward from front-lrv
/// (the file's author's correction of Chrisman's "7 → 6"), and +10 for docking at LRV
/// (backup from back-lrv reaches docked-lrv with probability 0.7, so R = 7).
/// Start: docked-mrv. Equals shuttle.95.POMDP exactly (its states and observations are numbered).
Pomdp shuttle();

}  // namespace ppi::domains
