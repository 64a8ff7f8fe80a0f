format: activecal-dataset/1
name: x
