# The seeds of the CI campaign's regression reference (reference/ci_seeds; docs/workflow.md:
# Regression reference of the CI campaign):
#   snakemake --cores 2 reference --configfile config/ci.yaml config/ci_reference_seeds.yaml
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
