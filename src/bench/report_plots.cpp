#include "bench/report_plots.hpp"

#include "bench/frame_statistics.hpp"
#include "core/error.hpp"
#include "image/image_file.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace conifer::bench {

PlotSpec timeVsErrorPlot(const std::vector<Record>& records, const std::string& scenario) {
    PlotSpec p;
    p.title = "time vs error: " + scenario;
    std::vector<const Record*> rs;
    for (const Record& r : records)
        if (r.scenario == scenario) rs.push_back(&r);
    std::vector<double> xs, ys;
    std::vector<CostErrorPoint> points;
    for (std::size_t i = 0; i < rs.size(); ++i) {
        Series s;
        s.name = rs[i]->policy;
        s.color = seriesColor(i);
        s.lines = false;
        s.x = {rs[i]->frameMsMedian};
        s.y = {rs[i]->rmse};
        xs.push_back(rs[i]->frameMsMedian);
        ys.push_back(rs[i]->rmse);
        points.push_back({rs[i]->frameMsMedian, rs[i]->rmse});
        p.series.push_back(s);
    }
    Series front;
    front.name = "pareto front";
    front.color = {0.55f, 0.55f, 0.55f};
    front.markers = false;
    for (std::size_t i : paretoFront(points)) {
        front.x.push_back(points[i].costMs);
        front.y.push_back(points[i].error);
    }
    p.series.insert(p.series.begin(), front);
    p.x = fitAxis("frame time median (ms)", xs, true);
    p.y = fitAxis("rmse vs reference", ys, true);
    if (!rs.empty())
        p.notes = {std::to_string(rs.front()->width) + "x" + std::to_string(rs.front()->height) +
                       ", lower left is better; rmse in linear radiance against the level 0 reference",
                   "each marker one policy"};
    return p;
}

PlotSpec timeVsTreesPlot(const std::vector<Record>& records) {
    PlotSpec p;
    p.title = "frame time vs trees";
    std::map<std::string, std::vector<const Record*>> byPolicy;
    std::vector<std::string> order;
    for (const Record& r : records) {
        if (r.group != "5.2" && r.group != "large") continue;
        if (!byPolicy.count(r.policy)) order.push_back(r.policy);
        byPolicy[r.policy].push_back(&r);
    }
    std::vector<double> xs, ys;
    for (std::size_t i = 0; i < order.size(); ++i) {
        auto& rs = byPolicy[order[i]];
        std::sort(rs.begin(), rs.end(), [](auto* a, auto* b) { return a->trees < b->trees; });
        Series s;
        s.name = order[i];
        s.color = seriesColor(i);
        for (const Record* r : rs) {
            s.x.push_back(static_cast<double>(r->trees));
            s.y.push_back(r->frameMsMedian);
            xs.push_back(static_cast<double>(r->trees));
            ys.push_back(r->frameMsMedian);
        }
        p.series.push_back(s);
    }
    p.x = fitAxis("trees in the scene", xs, true);
    p.y = fitAxis("frame time median (ms)", ys, true);
    p.notes = {"seed 5.2 relief (36..204 trees) and the 1,000 / 10,000 tree forests, scene cameras"};
    return p;
}

std::string fileSlug(const std::string& name) {
    std::string s;
    for (char c : name) {
        const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
        if (keep) s += c;
        else if (!s.empty() && s.back() != '_') s += '_';
    }
    while (!s.empty() && s.back() == '_') s.pop_back();
    return s.empty() ? "scenario" : s;
}

std::vector<std::filesystem::path> writeBenchPlots(const std::filesystem::path& dir, const std::vector<Record>& records) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw InputError(dir.string(), "cannot create the plot folder: " + ec.message());
    std::vector<std::filesystem::path> written;
    std::map<std::string, int> policies, trees;
    std::vector<std::string> order;
    for (const Record& r : records) {
        if (!policies.count(r.scenario)) order.push_back(r.scenario);
        ++policies[r.scenario];
        trees[r.scenario] = static_cast<int>(r.trees);
    }
    // The overview: the scenario with the most policies, then the most trees.
    std::string best;
    for (const std::string& s : order) {
        if (policies[s] < 2) continue;
        if (best.empty() || policies[s] > policies[best] || (policies[s] == policies[best] && trees[s] > trees[best])) best = s;
        const auto file = dir / ("time_vs_error_" + fileSlug(s) + ".png");
        image::writeImage(file.string(), drawPlot(timeVsErrorPlot(records, s)), {{"Software", "conifer bench"}});
        written.push_back(file);
    }
    if (!best.empty()) {
        const auto file = dir / "time_vs_error.png";
        image::writeImage(file.string(), drawPlot(timeVsErrorPlot(records, best)), {{"Software", "conifer bench"}});
        written.push_back(file);
    }
    const PlotSpec trees_ = timeVsTreesPlot(records);
    if (!trees_.series.empty()) {
        const auto file = dir / "time_vs_trees.png";
        image::writeImage(file.string(), drawPlot(trees_), {{"Software", "conifer bench"}});
        written.push_back(file);
    }
    return written;
}

} // namespace conifer::bench
