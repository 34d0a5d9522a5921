# ROS map_server map of a small warehouse: 12 m x 8 m at 5 cm (240 x 160 cells).
# Black: walls and shelves; grey (205): not mapped (unknown); white: free.
image: warehouse.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
