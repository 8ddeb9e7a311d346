// extrudem — CGAL's 2D alpha shape for the filament-width scanner's cross-sections.
#pragma once

#include <lib/serialization/Serializable.hpp>

namespace yade {

/*! Outline of a planar point set: the regularized alpha shape of CGAL (Alpha_shape_2).

Used by ``extrudem.scanner`` on points sampled on the circles where the particles cut a
cross-section: with alpha of the order of a particle radius the shape is the section's outline.
*/
class AlphaShape2D : public Serializable {
public:
	//! Boundary edges of the regularized alpha shape, as consecutive pairs of end points.
	std::vector<Vector2r> boundaryEdges(const std::vector<Vector2r>& points) const;
	//! Area of the regularized alpha shape [m^2] (sum of its interior triangles).
	Real area(const std::vector<Vector2r>& points) const;
	void postLoad(AlphaShape2D&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(AlphaShape2D, Serializable,
		"Regularized 2D alpha shape of a point set, computed by CGAL (``Alpha_shape_2``, exact predicates). "
		"``radius`` is the alpha radius [m] (CGAL's alpha is its square): a triangle of the Delaunay "
		"triangulation belongs to the shape when its circumradius is at most ``radius``.",
		((Real, radius, 1e-3, Attr::triggerPostLoad, "Alpha radius [m], > 0."))
		,
		,
		.def("boundaryEdges", &AlphaShape2D::boundaryEdges, (boost::python::arg("points")), "Boundary edges [(a, b), ...] flattened to [a0, b0, a1, b1, ...] (Vector2).")
		.def("area", &AlphaShape2D::area, (boost::python::arg("points")), "Area of the shape [m²].")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(AlphaShape2D);

} // namespace yade
