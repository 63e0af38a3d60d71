; Rovers (the paper's sections 5 and 7): IPC's Rover domain with motion. Waypoints are
; configurations of the rovers, so `navigate` carries a path of the rover around every door
; where it is, and opening a door is a motion of the door itself, from its closed to its
; open pose (no rover opens it, as in the paper's original setup). Every other action is
; IPC's and changes no geometry. IPC's `at` of a rover is the object fluent (at ?r).
(define (domain rovers)
  (:requirements :typing :negative-preconditions :object-fluents :motion-constraints)
  (:types rover door - movable
          waypoint door-conf - configuration
          store camera mode lander objective)
  (:predicates (at_lander ?x - lander ?y - waypoint)
               (can_traverse ?r - rover ?x - waypoint ?y - waypoint)
               (equipped_for_soil_analysis ?r - rover)
               (equipped_for_rock_analysis ?r - rover)
               (equipped_for_imaging ?r - rover)
               (empty ?s - store) (full ?s - store)
               (have_rock_analysis ?r - rover ?w - waypoint)
               (have_soil_analysis ?r - rover ?w - waypoint)
               (calibrated ?c - camera ?r - rover)
               (supports ?c - camera ?m - mode)
               (available ?r - rover)
               (visible ?w - waypoint ?p - waypoint)
               (have_image ?r - rover ?o - objective ?m - mode)
               (communicated_soil_data ?w - waypoint)
               (communicated_rock_data ?w - waypoint)
               (communicated_image_data ?o - objective ?m - mode)
               (at_soil_sample ?w - waypoint)
               (at_rock_sample ?w - waypoint)
               (visible_from ?o - objective ?w - waypoint)
               (store_of ?s - store ?r - rover)
               (calibration_target ?i - camera ?o - objective)
               (on_board ?i - camera ?r - rover)
               (channel_free ?l - lander))
  (:functions (at ?r - rover) - waypoint
              (door-pose ?d - door) - door-conf
              (closed-pose ?d - door) - door-conf
              (open-pose ?d - door) - door-conf)

  (:action navigate
    :parameters (?r - rover ?x - waypoint ?y - waypoint)
    :precondition (and (can_traverse ?r ?x ?y) (available ?r) (= (at ?r) ?x) (visible ?x ?y)
                       (path ?r ?x ?y :avoid (forall (?d - door) (?d (door-pose ?d)))))
    :effect (assign (at ?r) ?y))

  ; The door slides from its closed pose into its open one; nothing else is in its way.
  (:action open
    :parameters (?d - door ?from ?to - door-conf)
    :precondition (and (= (door-pose ?d) ?from) (= (closed-pose ?d) ?from)
                       (= (open-pose ?d) ?to) (path ?d ?from ?to))
    :effect (assign (door-pose ?d) ?to))

  (:action sample_soil
    :parameters (?x - rover ?s - store ?p - waypoint)
    :precondition (and (= (at ?x) ?p) (at_soil_sample ?p) (equipped_for_soil_analysis ?x)
                       (store_of ?s ?x) (empty ?s))
    :effect (and (not (empty ?s)) (full ?s) (have_soil_analysis ?x ?p)
                 (not (at_soil_sample ?p))))

  (:action sample_rock
    :parameters (?x - rover ?s - store ?p - waypoint)
    :precondition (and (= (at ?x) ?p) (at_rock_sample ?p) (equipped_for_rock_analysis ?x)
                       (store_of ?s ?x) (empty ?s))
    :effect (and (not (empty ?s)) (full ?s) (have_rock_analysis ?x ?p)
                 (not (at_rock_sample ?p))))

  (:action drop
    :parameters (?x - rover ?y - store)
    :precondition (and (store_of ?y ?x) (full ?y))
    :effect (and (not (full ?y)) (empty ?y)))

  ; `(not (calibrated ?i ?r))` is the original setup's, not IPC's: no second calibration.
  (:action calibrate
    :parameters (?r - rover ?i - camera ?t - objective ?w - waypoint)
    :precondition (and (equipped_for_imaging ?r) (calibration_target ?i ?t) (= (at ?r) ?w)
                       (visible_from ?t ?w) (on_board ?i ?r) (not (calibrated ?i ?r)))
    :effect (calibrated ?i ?r))

  (:action take_image
    :parameters (?r - rover ?p - waypoint ?o - objective ?i - camera ?m - mode)
    :precondition (and (calibrated ?i ?r) (on_board ?i ?r) (equipped_for_imaging ?r)
                       (supports ?i ?m) (visible_from ?o ?p) (= (at ?r) ?p))
    :effect (and (have_image ?r ?o ?m) (not (calibrated ?i ?r))))

  ; IPC's communicate actions also delete and add back (available ?r) and
  ; (channel_free ?l), which leaves both as they were; they are left out here.
  (:action communicate_soil_data
    :parameters (?r - rover ?l - lander ?p - waypoint ?x - waypoint ?y - waypoint)
    :precondition (and (= (at ?r) ?x) (at_lander ?l ?y) (have_soil_analysis ?r ?p)
                       (visible ?x ?y) (available ?r) (channel_free ?l))
    :effect (communicated_soil_data ?p))

  (:action communicate_rock_data
    :parameters (?r - rover ?l - lander ?p - waypoint ?x - waypoint ?y - waypoint)
    :precondition (and (= (at ?r) ?x) (at_lander ?l ?y) (have_rock_analysis ?r ?p)
                       (visible ?x ?y) (available ?r) (channel_free ?l))
    :effect (communicated_rock_data ?p))

  (:action communicate_image_data
    :parameters (?r - rover ?l - lander ?o - objective ?m - mode ?x - waypoint ?y - waypoint)
    :precondition (and (= (at ?r) ?x) (at_lander ?l ?y) (have_image ?r ?o ?m)
                       (visible ?x ?y) (available ?r) (channel_free ?l))
    :effect (communicated_image_data ?o ?m)))
