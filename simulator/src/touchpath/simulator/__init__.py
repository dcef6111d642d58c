"""The MuJoCo simulator: the paper's arm, IK, contact sensing, the executor and its server.

Modules, from the bottom up:

* ``arm``: the 6-DOF arm of Table A1 on MjSpec (``add_arm``), ``PAPER_DH``, ``dh_fk``.
* ``model``: ``build_model(task, seed)``: scene MJCF + arm + held object + the scene's hooks.
* ``pose``: wire poses (rotation vectors relative to R_ref) <-> absolute rotations.
* ``ik``: damped-least-squares IK on the ``tcp`` site (``IKSolver``), single pose and path.
* ``sensing``: external joint torques from contact -> TCP wrench, seeded noise.
* ``sim``: ``ArmSim``, one MjData with the PD servo inputs, sensor and scene dynamics.
* ``follow``: speed checks, IK plan, per-tick references and the 1 kHz loop.
* ``executor``: ``MujocoExecutor``, the ``touchpath.bridge.executor.Executor`` of the simulator.
* ``server``: ``touchpath sim`` (its benchmark, ``touchpath bench sim``, is
  ``touchpath.bench.simulator``, outside the shipped packages).
* ``scene_dynamics``, ``render``, ``render_cli``: the scenes' perturbation, moving cart and
  offscreen rendering (kept with the scenes' owner).

Nothing is imported here, so ``import touchpath.simulator.x`` loads only what ``x`` needs.
"""
