#pragma once
// Closed-form inversion of the point-dipole field: the point of the quadrant rho >= 0, z >= 0 where
// a dipole m Ez (m > 0) at the origin produces a given (B_rho, B_z). Exact for a point dipole; the
// fast initial guess for localization against the exact EPM field
// (controller/field_localization.h). A dipole of negative moment is handled by the caller flipping
// the field (B is linear in m). Never throws, never allocates.
namespace capsim::controller {

// moment: |m|, A m^2, > 0. B_rho >= 0: magnitude of the field component normal to Ez (T); B_z (T).
// Returns true and sets *rho, *z (m, both >= 0); false (outputs untouched) for a non-positive or
// non-finite moment, a negative or non-finite B_rho, a non-finite B_z, or a zero field.
bool InvertDipoleFieldRhoZ(double moment, double B_rho, double B_z, double* rho, double* z);

}  // namespace capsim::controller
