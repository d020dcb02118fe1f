# datasets-synthetic
