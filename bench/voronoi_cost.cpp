// What a Voronoi strain would cost: CGAL's Delaunay triangulation of the particles' centres and the volumes of their
// bounded Voronoi cells (each finite edge's dual facet, the circumcentres around it, a pyramid on either side), timed
// over 20 repetitions. Input: a text file of "x y z r" rows (one per particle).
//
//   g++ -O2 -march=native -o /tmp/voronoi_cost bench/voronoi_cost.cpp -lgmp && /tmp/voronoi_cost centres.txt
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <chrono>
#include <fstream>
#include <iostream>
#include <vector>
typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Triangulation_vertex_base_with_info_3<int, K> Vb;
typedef CGAL::Delaunay_triangulation_cell_base_3<K> Cb;
typedef CGAL::Triangulation_data_structure_3<Vb, Cb> Tds;
typedef CGAL::Delaunay_triangulation_3<K, Tds> DT;
typedef K::Point_3 P;
typedef K::Vector_3 V;
int main(int argc, char** argv) {
	std::ifstream in(argv[1]);
	double scale = argc > 2 ? atof(argv[2]) : 1.0;
	std::vector<std::pair<P, int>> pts;
	double x, y, z, r;
	int k = 0;
	while (in >> x >> y >> z >> r) pts.push_back({P(x * scale, y * scale, z * scale), k++});
	int reps = 20;
	std::vector<double> vol(pts.size(), 0);
	auto t0 = std::chrono::steady_clock::now();
	double tb = 0, tv = 0;
	int bounded = 0;
	for (int rep = 0; rep < reps; rep++) {
		auto a = std::chrono::steady_clock::now();
		DT dt(pts.begin(), pts.end());
		auto b = std::chrono::steady_clock::now();
		std::fill(vol.begin(), vol.end(), 0.0);
		std::vector<char> open(pts.size(), 0);
		for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c)
			if (dt.is_infinite(c))
				for (int i = 0; i < 4; i++)
					if (!dt.is_infinite(c->vertex(i))) open[c->vertex(i)->info()] = 1;
		// every finite edge: its Voronoi facet (circumcentres around it) shared by both ends' cells
		for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
			auto v1 = e->first->vertex(e->second), v2 = e->first->vertex(e->third);
			int i = v1->info(), j = v2->info();
			if (open[i] && open[j]) continue;
			auto circ = dt.incident_cells(*e), done = circ;
			bool inf = false;
			std::vector<P> poly;
			do {
				if (dt.is_infinite(circ)) { inf = true; break; }
				poly.push_back(dt.dual(circ));
			} while (++circ != done);
			if (inf) continue;
			V n = v2->point() - v1->point();
			double d = std::sqrt(n.squared_length());
			V area(0, 0, 0);
			for (size_t q = 1; q + 1 < poly.size(); q++) area = area + CGAL::cross_product(poly[q] - poly[0], poly[q + 1] - poly[0]);
			double A = 0.5 * std::abs(area * n) / d; // the polygon is planar, normal along n
			vol[i] += A * d / 6; vol[j] += A * d / 6;  // pyramid (1/3) A (d/2)
		}
		auto c = std::chrono::steady_clock::now();
		tb += std::chrono::duration<double>(b - a).count();
		tv += std::chrono::duration<double>(c - b).count();
		bounded = 0;
		for (size_t i = 0; i < pts.size(); i++) bounded += !open[i];
	}
	double sum = 0;
	for (double v : vol) sum += v;
	std::cout << pts.size() << " points, bounded " << bounded << ", build " << 1e3 * tb / reps << " ms, volumes " << 1e3 * tv / reps << " ms, sum " << sum << "\n";
}
