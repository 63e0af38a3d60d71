; Rovers, simplified (an example, not the paper's domain: that is rovers.pddl, IPC's rovers
; with motion): each rover drives through a door it opens at a button to its rock or soil
; sample, analyses it and sends the analysis, and photographs objectives around the sample
; with a calibrated camera; no stores, cameras, modes, visibility, lander or channel. Walls
; keep every rover in its own column. Calibrating, dropping and sending change no geometry.
(define (domain rovers-simple)
  (:requirements :typing :object-fluents :motion-constraints)
  (:types rover door - movable
          rover-conf door-conf - configuration
          sample objective)
  (:predicates (soil ?s - sample) (rock ?s - sample)
               (empty ?r - rover) (full ?r - rover)
               (analysed ?r - rover ?s - sample) (sent-analysis ?s - sample)
               (calibrated ?r - rover)
               (have-image ?r - rover ?o - objective) (sent-image ?o - objective))
  (:functions (pose ?r - rover) - rover-conf
              (door-pose ?d - door) - door-conf
              (open-pose ?d - door) - door-conf
              (button ?d - door) - rover-conf
              (sample-at ?s - sample) - rover-conf
              (objective-at ?o - objective) - rover-conf)
  (:action move
    :parameters (?r - rover ?from ?to - rover-conf)
    :precondition (and (= (pose ?r) ?from)
                       (path ?r ?from ?to :avoid (forall (?d - door) (?d (door-pose ?d)))))
    :effect (assign (pose ?r) ?to))
  (:action open
    :parameters (?r - rover ?d - door)
    :precondition (= (pose ?r) (button ?d))
    :effect (assign (door-pose ?d) (open-pose ?d)))
  (:action sample-soil
    :parameters (?r - rover ?s - sample)
    :precondition (and (soil ?s) (empty ?r) (= (pose ?r) (sample-at ?s)))
    :effect (and (not (empty ?r)) (full ?r) (analysed ?r ?s)))
  (:action sample-rock
    :parameters (?r - rover ?s - sample)
    :precondition (and (rock ?s) (empty ?r) (= (pose ?r) (sample-at ?s)))
    :effect (and (not (empty ?r)) (full ?r) (analysed ?r ?s)))
  (:action drop
    :parameters (?r - rover)
    :precondition (full ?r)
    :effect (and (not (full ?r)) (empty ?r)))
  (:action send-analysis
    :parameters (?r - rover ?s - sample)
    :precondition (analysed ?r ?s)
    :effect (sent-analysis ?s))
  (:action calibrate
    :parameters (?r - rover)
    :effect (calibrated ?r))
  (:action take-image
    :parameters (?r - rover ?o - objective)
    :precondition (and (calibrated ?r) (= (pose ?r) (objective-at ?o)))
    :effect (and (have-image ?r ?o) (not (calibrated ?r))))
  (:action send-image
    :parameters (?r - rover ?o - objective)
    :precondition (have-image ?r ?o)
    :effect (sent-image ?o)))
