"""Linear elastic solids: isotropic and orthotropic materials, 3D stiffness, Bond rotation, plane stress.

Voigt order everywhere is ``[11, 22, 33, 23, 13, 12]`` with engineering shear strains
(gamma_ij = 2 eps_ij). Moduli are in Pa, densities in kg/m^3.

References
----------
R. M. Jones, *Mechanics of Composite Materials*, 2nd ed., Taylor & Francis, 1999, ch. 2
(compliance of an orthotropic solid, restrictions on the engineering constants, Eq. 2.89-2.92).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foiltools.arrays import FloatArray
from foiltools.errors import InputError

__all__ = [
    "OrthotropicMaterial",
    "bond_matrix",
    "isotropic_material",
    "rotated_stiffness",
    "transversely_isotropic_material",
]


def _check_positive(name: str, field: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
        raise InputError(f"{name}.{field}", f"expected a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class OrthotropicMaterial:
    """An orthotropic linear elastic solid in its material axes 1, 2, 3.

    An isotropic solid is the special case built by :func:`isotropic_material`.

    Attributes
    ----------
    name
        Label used in messages and outputs.
    e1, e2, e3
        Young's moduli along the material axes, Pa.
    nu12, nu13, nu23
        Major Poisson ratios (nu_ij = -eps_j / eps_i under uniaxial stress along i).
    g12, g13, g23
        Shear moduli, Pa.
    density
        Mass density, kg/m^3.

    Raises
    ------
    InputError
        When a constant is not finite and positive, or when the compliance matrix is not positive
        definite (Jones, Eq. 2.89-2.92); the message names the constant to change.
    """

    name: str
    e1: float
    e2: float
    e3: float
    nu12: float
    nu13: float
    nu23: float
    g12: float
    g13: float
    g23: float
    density: float

    def __post_init__(self) -> None:
        for field in ("e1", "e2", "e3", "g12", "g13", "g23"):
            _check_positive(self.name, field, getattr(self, field))
        for field in ("nu12", "nu13", "nu23", "density"):
            value = getattr(self, field)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise InputError(f"{self.name}.{field}", f"expected a finite number, got {value!r}")
        if self.density < 0.0:
            raise InputError(f"{self.name}.density", f"expected a density >= 0 kg/m^3, got {self.density}")
        # Jones Eq. 2.90: |nu_ij| < sqrt(E_i / E_j) for each pair, then the determinant condition.
        pairs = (("nu12", self.e1, self.e2), ("nu13", self.e1, self.e3), ("nu23", self.e2, self.e3))
        for field, e_i, e_j in pairs:
            limit = math.sqrt(e_i / e_j)
            if abs(getattr(self, field)) >= limit:
                raise InputError(
                    f"{self.name}.{field}",
                    f"|{field}| must be below sqrt(E_i/E_j) = {limit:.4g} for a positive definite "
                    f"compliance, got {getattr(self, field)}",
                )
        nu21 = self.nu12 * self.e2 / self.e1
        nu31 = self.nu13 * self.e3 / self.e1
        nu32 = self.nu23 * self.e3 / self.e2
        determinant = 1.0 - self.nu12 * nu21 - self.nu23 * nu32 - self.nu13 * nu31 - 2.0 * nu21 * nu32 * self.nu13
        if determinant <= 0.0:
            raise InputError(
                f"{self.name}.nu23",
                "the Poisson ratios nu12, nu13, nu23 together make the compliance indefinite "
                f"(1 - nu12 nu21 - nu23 nu32 - nu13 nu31 - 2 nu21 nu32 nu13 = {determinant:.4g} <= 0); "
                "lower one of them",
            )

    @property
    def is_isotropic(self) -> bool:
        """True when all three directions have the same constants (within 1e-12 relative)."""
        e, nu = self.e1, self.nu12
        g = e / (2.0 * (1.0 + nu))
        close = lambda a, b: abs(a - b) <= 1e-12 * max(abs(a), abs(b), 1e-300)  # noqa: E731
        return (
            close(self.e2, e)
            and close(self.e3, e)
            and close(self.nu13, nu)
            and close(self.nu23, nu)
            and close(self.g12, g)
            and close(self.g13, g)
            and close(self.g23, g)
        )

    def compliance_matrix(self) -> FloatArray:
        """3D compliance S (6, 6) in material axes, Voigt order [11, 22, 33, 23, 13, 12], 1/Pa."""
        s = np.zeros((6, 6))
        s[0, 0], s[1, 1], s[2, 2] = 1.0 / self.e1, 1.0 / self.e2, 1.0 / self.e3
        s[0, 1] = s[1, 0] = -self.nu12 / self.e1
        s[0, 2] = s[2, 0] = -self.nu13 / self.e1
        s[1, 2] = s[2, 1] = -self.nu23 / self.e2
        s[3, 3], s[4, 4], s[5, 5] = 1.0 / self.g23, 1.0 / self.g13, 1.0 / self.g12
        return s

    def stiffness_matrix(self) -> FloatArray:
        """3D stiffness C (6, 6) in material axes, Voigt order [11, 22, 33, 23, 13, 12], Pa."""
        return np.asarray(np.linalg.inv(self.compliance_matrix()), dtype=float)

    def reduced_stiffness(self) -> FloatArray:
        """Plane-stress reduced stiffness Q (3, 3) in material axes, order [11, 22, 12], Pa.

        Q11 = E1/(1 - nu12 nu21), Q12 = nu12 E2/(1 - nu12 nu21), Q22 = E2/(1 - nu12 nu21), Q66 = G12
        (Jones Eq. 2.61).
        """
        nu21 = self.nu12 * self.e2 / self.e1
        factor = 1.0 - self.nu12 * nu21
        return np.array(
            [
                [self.e1 / factor, self.nu12 * self.e2 / factor, 0.0],
                [self.nu12 * self.e2 / factor, self.e2 / factor, 0.0],
                [0.0, 0.0, self.g12],
            ]
        )

    def transverse_shear_stiffness(self) -> FloatArray:
        """Transverse shear stiffness (2, 2) in material axes, order [23, 13], Pa."""
        return np.diag([self.g23, self.g13])


def isotropic_material(name: str, e: float, nu: float, density: float) -> OrthotropicMaterial:
    """An isotropic solid with Young's modulus ``e`` (Pa), Poisson ratio ``nu`` and density (kg/m^3).

    Raises
    ------
    InputError
        When ``nu`` is outside (-1, 0.5) or ``e`` is not positive.
    """
    _check_positive(name, "e", e)
    if not (isinstance(nu, (int, float)) and -1.0 < nu < 0.5):
        raise InputError(f"{name}.nu", f"expected a Poisson ratio in (-1, 0.5) for a stable solid, got {nu!r}")
    g = e / (2.0 * (1.0 + nu))
    return OrthotropicMaterial(name, e, e, e, nu, nu, nu, g, g, g, density)


def transversely_isotropic_material(
    name: str, e1: float, e2: float, nu12: float, g12: float, nu23: float, density: float
) -> OrthotropicMaterial:
    """A solid isotropic in the 2-3 plane (a unidirectional ply, fibres along axis 1).

    E3 = E2, nu13 = nu12, G13 = G12 and G23 = E2 / (2 (1 + nu23)).
    """
    _check_positive(name, "e2", e2)
    if not (isinstance(nu23, (int, float)) and -1.0 < nu23 < 1.0):
        raise InputError(f"{name}.nu23", f"expected nu23 in (-1, 1), got {nu23!r}")
    g23 = e2 / (2.0 * (1.0 + nu23))
    return OrthotropicMaterial(name, e1, e2, e2, nu12, nu12, nu23, g12, g12, g23, density)


_VOIGT_PAIRS = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))


def bond_matrix(rotation: FloatArray) -> FloatArray:
    """Bond stress-transformation matrix for Voigt order [11, 22, 33, 23, 13, 12].

    Parameters
    ----------
    rotation : (..., 3, 3)
        Columns are the material axes expressed in the target frame: ``rotation[..., :, k]`` is
        material axis k.

    Returns
    -------
    (..., 6, 6)
        M such that sigma_target = M sigma_material and C_target = M C_material M^T (engineering
        shear strains; Bond 1943, e.g. Auld, *Acoustic Fields and Waves in Solids*, ch. 3).
    """
    a = np.asarray(rotation, dtype=float)
    m = np.empty((*a.shape[:-2], 6, 6))
    for row, (i, j) in enumerate(_VOIGT_PAIRS):
        for col, (k, l) in enumerate(_VOIGT_PAIRS):
            if col < 3:
                m[..., row, col] = a[..., i, k] * a[..., j, l]
            else:
                m[..., row, col] = a[..., i, k] * a[..., j, l] + a[..., i, l] * a[..., j, k]
    return m


def rotated_stiffness(stiffness: FloatArray, rotation: FloatArray) -> FloatArray:
    """Stiffness (..., 6, 6) rotated from material axes to the frame of ``rotation`` (see bond_matrix)."""
    m = bond_matrix(rotation)
    return np.einsum("...ij,...jk,...lk->...il", m, np.asarray(stiffness, dtype=float), m)
