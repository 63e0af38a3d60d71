; Park in the dock: its spots dock-0, dock-1, ... come from the region `dock` of park.yaml.
(define (problem park)
  (:domain park)
  (:map "park.yaml")
  (:objects r1 - robot s - robot-conf)
  (:init
    (= (pose r1) s))
  (:goal (exists (?c - robot-conf) (and (in-dock ?c) (= (pose r1) ?c)))))
