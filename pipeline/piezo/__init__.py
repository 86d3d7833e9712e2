"""The piezo stage: the wheel with 2 x 15 PZT patches, K_ij, C^S, Θ, shunts, Tables 5-8.

Layers inside the package point one way: material, fe (coupled FE and the
reduced model), harmonic (cyclic reduction), fullfe (shunted full FE), cyclic
(the ring from one sector), model (mesh and assembly of the wheel), solve,
shunt and design (K², capacitances, shunts, Table 8 circuits), paper, response
(receptances, Table 8), outputs; the actions run, bench, convergence and the
figures fig07, fig08, fig12 (which read result files only) on top.
"""
