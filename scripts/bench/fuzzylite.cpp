/*
 * Host timing of fuzzylite 6's Engine::process() on the paper's controller
 * (the FLL that `fuzzyc build --target fll` writes). Reads the input list
 * ("e de" lines) from argv[2]; writes the outputs to argv[3] ("v_l v_r"
 * lines, full precision) and prints "fuzzylite NS" (best of 7 rounds, ns
 * per evaluation: set both inputs, process(), read both outputs).
 */
#include <fl/Headers.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <utility>
#include <vector>

int main(int argc, char **argv)
{
    if (argc != 4) {
        std::fprintf(stderr, "usage: %s FILE.fll INPUTS OUTPUTS\n", argv[0]);
        return 2;
    }
    std::unique_ptr<fl::Engine> engine(fl::FllImporter().fromFile(argv[1]));
    std::string why;
    if (!engine->isReady(&why)) {
        std::fprintf(stderr, "engine not ready: %s\n", why.c_str());
        return 2;
    }
    std::vector<std::pair<double, double>> list;
    std::ifstream in(argv[2]);
    double e, de;
    while (in >> e >> de) {
        list.emplace_back(e, de);
    }
    fl::InputVariable *ie = engine->getInputVariable(0);
    fl::InputVariable *id = engine->getInputVariable(1);
    fl::OutputVariable *ol = engine->getOutputVariable(0);
    fl::OutputVariable *orr = engine->getOutputVariable(1);
    // The .fz clamps inputs to their ranges; so does fuzzylite's lock-range.
    FILE *out = std::fopen(argv[3], "w");
    for (auto &p : list) {
        ie->setValue(p.first);
        id->setValue(p.second);
        engine->process();
        std::fprintf(out, "%.9g %.9g\n", ol->getValue(), orr->getValue());
    }
    std::fclose(out);
    double best = 1e30, sink = 0;
    const int rounds = 50;
    for (int rep = 0; rep < 7; rep++) {
        auto t0 = std::chrono::steady_clock::now();
        for (int r = 0; r < rounds; r++) {
            for (auto &p : list) {
                ie->setValue(p.first);
                id->setValue(p.second);
                engine->process();
                sink += ol->getValue() + orr->getValue();
            }
        }
        double t = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0)
                       .count() /
                   (double(rounds) * list.size());
        if (t < best) {
            best = t;
        }
    }
    std::printf("fuzzylite %.3f\n", best);
    return sink == 0.5 ? 1 : 0;
}
