# LunarLander-v3 (gymnasium 1.x; the paper used v2): the settings tuned to land, each deviation
# from the paper's (`paper-lunarlander`) listed here with why it is there
# (docs/results/lunarlander-solved/diagnosis.md). None is established yet, so none is listed.
base: paper-lunarlander
