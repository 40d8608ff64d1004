# The committed gallery's figure list while a sweep is still missing: the paper profile, limited to the
# figures whose cubes had finished (resonance_A and resonance_A_zoom, behind fig:resonanceA, had not).
# snakemake --cores 2 --configfile config/paper.yaml config/paper_partial.yaml
figures: [lincomp, lmcompA, periodiag, FreqMu1A0.3, periodorbit, periodiagA, resonancemu, SwimBvsMut, SwimMode,
          mutscaling, boundarylayer, SwimBvsA, SwimModeA]
