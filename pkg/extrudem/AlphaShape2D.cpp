// extrudem — AlphaShape2D: CGAL Alpha_shape_2 in regularized mode.
#include <pkg/extrudem/AlphaShape2D.hpp>
#include <pkg/extrudem/HcssEffect.hpp>
#include <CGAL/Alpha_shape_2.h>
#include <CGAL/Alpha_shape_face_base_2.h>
#include <CGAL/Alpha_shape_vertex_base_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace yade {

YADE_PLUGIN((AlphaShape2D));

namespace {
	using K     = CGAL::Exact_predicates_inexact_constructions_kernel;
	using Vb    = CGAL::Alpha_shape_vertex_base_2<K>;
	using Fb    = CGAL::Alpha_shape_face_base_2<K>;
	using Tds   = CGAL::Triangulation_data_structure_2<Vb, Fb>;
	using CgalAlphaShape = CGAL::Alpha_shape_2<CGAL::Delaunay_triangulation_2<K, Tds>>;

	CgalAlphaShape make(const std::vector<Vector2r>& points, Real radius)
	{
		std::vector<K::Point_2> pts;
		pts.reserve(points.size());
		for (const auto& p : points)
			pts.emplace_back(static_cast<double>(p[0]), static_cast<double>(p[1]));
		return CgalAlphaShape(pts.begin(), pts.end(), K::FT(static_cast<double>(radius * radius)), CgalAlphaShape::REGULARIZED);
	}
}

void AlphaShape2D::postLoad(AlphaShape2D&) { hcssRequire(radius > 0, "AlphaShape2D", "radius", radius, "> 0 [m]"); }

std::vector<Vector2r> AlphaShape2D::boundaryEdges(const std::vector<Vector2r>& points) const
{
	std::vector<Vector2r> out;
	if (points.size() < 3) return out;
	const CgalAlphaShape shape = make(points, radius);
	for (auto e = shape.alpha_shape_edges_begin(); e != shape.alpha_shape_edges_end(); ++e) {
		const auto s = shape.segment(*e);
		out.emplace_back(Real(s.source().x()), Real(s.source().y()));
		out.emplace_back(Real(s.target().x()), Real(s.target().y()));
	}
	return out;
}

Real AlphaShape2D::area(const std::vector<Vector2r>& points) const
{
	if (points.size() < 3) return 0;
	const CgalAlphaShape shape = make(points, radius);
	double      total = 0;
	for (auto f = shape.finite_faces_begin(); f != shape.finite_faces_end(); ++f)
		if (shape.classify(f) == CgalAlphaShape::INTERIOR) total += std::abs(static_cast<double>(shape.triangle(f).area()));
	return Real(total);
}

} // namespace yade
