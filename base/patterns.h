#pragma once
/**
 * @file base/patterns.h
 * The value patterns the modules' scene entries share (deal.II's Patterns), declared once.
 */
#include <deal.II/base/patterns.h>

namespace sphfem::base::patterns
{
  using dealii::Patterns::Anything;
  using dealii::Patterns::Bool;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::List;
  using dealii::Patterns::Selection;

  /// A number >= 0 (the entry's rules say whether 0 is allowed).
  inline const Double non_negative(0.0);
  /// Any number (the entry's rules check it).
  inline const Double any_double;
  /// One to three comma-separated numbers: a point or vector, one value per direction.
  inline const List coordinates(Double(), 1, 3, ",");
  inline const Anything any_text;
} // namespace sphfem::base::patterns
