"""The tie algebra of the 3D model's assembly steps (`fem3d.assembly`), on small hand-made systems.

References
----------
- A rigid link of lever arm r moves its slave by theta x r (small rotations); the cross product is
  the closed form. Each component is a sum of two products: 4 EPS of |theta| |r| covers its round-off.
- Eliminating u_s = sum_m c_m u_m gives u = T u_r with T = [I; C] on the masters and K_r = T^T K T
  (the master-slave elimination of C. A. Felippa, "Introduction to Finite Element Methods", lecture
  notes, University of Colorado Boulder, ch. 8 "MultiFreedom Constraints I"): a slave of a slave is
  substituted, a cycle has no solution. The small integer systems here are exact in float64.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from fem3d.assembly import Constraints, DofLayout, eliminated
from foiltools.errors import InputError
from round_off import EPS


def test_rigid_offset_moves_slaves_by_theta_cross_offset():
    """Two links, slaves 0-2 and 3-5 on rotations 6-8: u_slave = theta x offset."""
    slave = np.array([[0, 1, 2], [3, 4, 5]])
    rotation = np.array([[6, 7, 8], [6, 7, 8]])
    offset = np.array([[0.3, -0.1, 0.2], [-0.05, 0.4, 0.1]])
    tied = eliminated(sp.identity(9, format="csr"), Constraints.rigid_offset(slave, rotation, offset))
    theta = np.array([2e-3, -1e-3, 3e-3])
    u = tied.transformation @ theta  # the masters are the three rotations
    np.testing.assert_array_equal(tied.masters, [6, 7, 8])
    expected = np.cross(theta, offset)
    assert np.abs(u[:6].reshape(2, 3) - expected).max() <= 4 * EPS * np.abs(theta).max() * np.abs(offset).max()
    np.testing.assert_array_equal(u[6:], theta)


def test_combined_constraints_keep_their_order():
    """`combined` and `+` concatenate the terms in order (the order in which duplicate terms add up)."""
    first = Constraints(np.array([3]), np.array([0]), np.array([0.5]))
    second = Constraints(np.array([4, 4]), np.array([1, 2]), np.array([0.25, 0.75]))
    both = first + second
    np.testing.assert_array_equal(both.rows, [3, 4, 4])
    np.testing.assert_array_equal(both.cols, [0, 1, 2])
    np.testing.assert_array_equal(both.values, [0.5, 0.25, 0.75])
    assert Constraints.combined([]).is_empty and both.rows.dtype == np.int64


def test_elimination_substitutes_a_slave_of_a_slave_and_refuses_a_cycle():
    """u_2 = 0.5 u_1 and u_1 = 2 u_0 give u_2 = u_0; u_1 = u_2, u_2 = u_1 is a cycle."""
    chain = Constraints(np.array([2, 1]), np.array([1, 0]), np.array([0.5, 2.0]))
    stiffness = sp.diags([1.0, 2.0, 3.0, 4.0]).tocsr()
    tied = eliminated(stiffness, chain)
    np.testing.assert_array_equal(tied.masters, [0, 3])
    np.testing.assert_array_equal(tied.reduced_index, [0, -1, -1, 1])
    np.testing.assert_array_equal(tied.transformation.toarray(), [[1, 0], [2, 0], [1, 0], [0, 1]])
    # K_r = T^T K T: 1 + 2 * 2^2 + 3 * 1^2 on u_0; slaves among the fixed DOFs are ignored
    np.testing.assert_array_equal(tied.stiffness.toarray(), [[12.0, 0.0], [0.0, 4.0]])
    np.testing.assert_array_equal(tied.free_dofs(np.array([1, 3])), [0])
    cycle = Constraints(np.array([1, 2]), np.array([2, 1]), np.array([1.0, 1.0]))
    with pytest.raises(InputError, match="cycle"):
        eliminated(stiffness, cycle)


def test_shell_dofs_pair_each_shell_point_translations_with_its_rotations():
    """Point 1 carries no rotation: the shell's DOFs are points 0 and 2, 6 each, translations first."""
    layout = DofLayout(
        n_foam=9,
        skin_translation=np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]]),
        skin_rotation=np.array([[9, 10, 11], [-1, -1, -1], [12, 13, 14]]),
        n_full=15,
    )
    np.testing.assert_array_equal(layout.shell_points, [0, 2])
    np.testing.assert_array_equal(layout.shell_dofs, [0, 1, 2, 9, 10, 11, 6, 7, 8, 12, 13, 14])
